// Bad input to `maif` gives one line on stderr and a non-zero exit, never a crash.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "run_maif.hpp"
#include "scratch_dir.hpp"

using maif::test::run_maif;

namespace {
void check_one_line_error(const std::string& args, const std::string& expected_fragment) {
  CAPTURE(args);
  const auto r = run_maif("sim --duration 0.01 --out " +
                          (maif::test::scratch_dir("maif_cli_err")).string() + " " + args);
  CAPTURE(r.err);
  CHECK(r.exit_code != 0);
  CHECK(r.exit_code < 128);  // not killed by a signal
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(expected_fragment) != std::string::npos);
}
}  // namespace

TEST_CASE("bad flags and values give a one-line error and a non-zero exit") {
  check_one_line_error("--gravity abc", "--gravity");
  check_one_line_error("--gravity nan", "--gravity");
  check_one_line_error("--controller foo", "unknown controller 'foo'");
  check_one_line_error("--q0 0,0,0,-1,0,0", "expected 7");
  check_one_line_error("--q0 0,0,0,nan,0,0,0", "not finite");
  check_one_line_error("--q0 0,0,0,0,0,0,0", "outside the joint limits");
  check_one_line_error("--gravity-comp maybe", "'on' or 'off'");
  check_one_line_error("--noise-q -1", "--noise-q");
  check_one_line_error("--no-such-flag", "no-such-flag");
}

TEST_CASE("a missing or malformed URDF gives a one-line error") {
  check_one_line_error("--urdf /nonexistent/robot.urdf", "no such file");
  const auto bad = maif::test::scratch_dir("maif_cli_bad") += ".urdf";
  std::ofstream(bad) << "<robot name='x'><link name='a'></robot>";
  check_one_line_error("--urdf " + bad.string(), "not a valid URDF");
  const auto truncated = maif::test::scratch_dir("maif_cli_truncated") += ".urdf";
  const std::string full = maif::test::slurp(MAIF_SOURCE_DIR "/data/panda.urdf");
  std::ofstream(truncated) << full.substr(0, full.size() / 2);
  check_one_line_error("--urdf " + truncated.string(), "URDF");
}

TEST_CASE("every subcommand's --help documents its flags with units and defaults") {
  const auto top = run_maif("--help");
  CHECK(top.exit_code == 0);
  CHECK(top.out.find("sim") != std::string::npos);
  const auto sim = run_maif("sim --help");
  CHECK(sim.exit_code == 0);
  for (const char* flag : {"--controller", "--duration", "--out", "--gravity", "--gravity-comp", "--q0", "--seed",
                           "--urdf", "--stiffness", "--noise-q"})
    CHECK(sim.out.find(flag) != std::string::npos);
  CHECK(sim.out.find("[s]") != std::string::npos);
  CHECK(sim.out.find("[m/s^2]") != std::string::npos);
  CHECK(sim.out.find("=9.81") != std::string::npos);
}

TEST_CASE("maif babble: bad values give a one-line error, and a small run writes a readable dataset") {
  const std::string out = (maif::test::scratch_dir("maif_cli_babble")).string();
  for (const auto& [args, fragment] : std::vector<std::pair<std::string, std::string>>{
           {"--samples 0", "--samples"},
           {"--samples 10 --ranges moon", "unknown joint range"},
           {"--samples 10 --size 3", "--size"},
           {"--samples 10 --controller zero", "bpc or paif"},
           {"--samples abc", "--samples"}}) {
    CAPTURE(args);
    const auto r = run_maif("babble --out " + out + " " + args);
    CAPTURE(r.err);
    CHECK(r.exit_code != 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') <= 2);  // a progress line may precede the error
    CHECK(r.err.find(fragment) != std::string::npos);
  }
  const auto ok = run_maif("babble --samples 30 --size 32 --interval 0.01 --goal-time 0.2 --out " + out);
  REQUIRE(ok.exit_code == 0);
  CHECK(std::filesystem::file_size(std::filesystem::path(out) / "images.npy") == 128 + 30 * 32 * 32);
  CHECK(maif::test::slurp(std::filesystem::path(out) / "meta.json").find("\"sha256\"") != std::string::npos);
}
