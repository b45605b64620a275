#pragma once
// Runs the built `maif` executable with arguments, capturing exit code, stdout and stderr; and
// `maif sim` into a fresh temporary directory, returning its summary.json.
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include "scratch_dir.hpp"

namespace maif::test {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline RunResult run_maif(const std::string& args) {
  // Per-process, per-call capture files: ctest runs several test executables at once, and a shared
  // file name let one test read another's stderr (CI saw an empty stderr that way).
  static int call_count = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(call_count++);
  const auto out = dir / ("maif_test_stdout_" + tag + ".txt"), err = dir / ("maif_test_stderr_" + tag + ".txt");
  const std::string cmd = std::string(MAIF_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// `maif sim ARGS --out <tmp>/DIR_NAME` (the directory emptied first); requires exit code 0 and
// returns the parsed summary.json.
inline nlohmann::json run_sim(const std::string& dir_name, const std::string& args) {
  const auto dir = scratch_dir(dir_name);
  std::filesystem::remove_all(dir);
  const auto r = run_maif("sim " + args + " --out " + dir.string());
  CAPTURE(r.err);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(slurp(dir / "summary.json"));
}

}  // namespace maif::test
