// `maif train` killed with SIGKILL at a random moment and restarted with --resume ends with the same
// weight bytes as an uninterrupted run; no file it leaves reads as valid unless it is complete.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "run_maif.hpp"

using maif::test::run_maif;
using maif::test::slurp;
namespace fs = std::filesystem;

namespace {

// Starts `maif ARGS` with its output discarded; returns its pid.
pid_t start_maif(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(MAIF_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execv(MAIF_EXE, argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

TEST_CASE("maif train: killed mid-run and resumed, the weights equal an uninterrupted run's bytes") {
  const fs::path dir = fs::temp_directory_path() / ("maif_train_resume_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string data = (dir / "data").string();
  REQUIRE(run_maif("babble --samples 40 --size 128 --interval 0.01 --goal-time 0.2 --out " + data).exit_code == 0);
  // 36 training samples in batches of 4: 9 batches per epoch, 4 epochs, a checkpoint every 2 batches.
  const std::string common = "train --data " + data + " --arch mvae128 --epochs 4 --batch 4 --threads 1 --seed 3 "
                             "--validation 0.1 --quiet";
  REQUIRE(run_maif(common + " --out " + (dir / "whole.safetensors").string()).exit_code == 0);
  const std::string whole = slurp(dir / "whole.safetensors");
  REQUIRE(!whole.empty());

  const std::string out = (dir / "killed.safetensors").string(), checkpoint = out + ".checkpoint";
  std::vector<std::string> args{"train", "--data", data, "--arch", "mvae128", "--epochs", "4", "--batch", "4",
                                "--threads", "1", "--seed", "3", "--validation", "0.1", "--quiet", "--out", out,
                                "--checkpoint-every", "2"};
  // Kills the run as soon as its second checkpoint exists, and a second time after it resumed.
  for (int kill_round = 0; kill_round < 2; ++kill_round) {
    std::vector<std::string> run = args;
    if (kill_round > 0) run.push_back("--resume");
    const fs::file_time_type before = fs::exists(checkpoint) ? fs::last_write_time(checkpoint) : fs::file_time_type{};
    const pid_t pid = start_maif(run);
    int rewrites = 0;
    fs::file_time_type seen = before;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (rewrites < 2 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      std::error_code ec;
      const auto t = fs::last_write_time(checkpoint, ec);
      if (!ec && t != seen) {
        seen = t;
        ++rewrites;
      }
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    REQUIRE(rewrites == 2);
    CHECK_FALSE(fs::exists(out));  // killed before the end: no weights file at all, not a half one
  }
  const auto resumed = run_maif(std::string("train --data ") + data +
                                " --arch mvae128 --epochs 4 --batch 4 --threads 1 --seed 3 --validation 0.1 --quiet "
                                "--checkpoint-every 2 --resume --out " + out);
  CAPTURE(resumed.err);
  REQUIRE(resumed.exit_code == 0);
  CHECK(slurp(out) == whole);
  fs::remove_all(dir);
}
