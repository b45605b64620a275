// Files written through a temporary name: complete or absent under their own name, never half, also
// when the writer is killed at a random moment.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "maif/atomic_file.hpp"
#include "maif/nets/safetensors.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace maif;

namespace {

std::size_t files_in(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

nets::SafetensorsFile big_file(int version) {
  nets::SafetensorsFile f;
  f.tensors["w"] = nets::Tensor{{1024, 1024}, std::vector<float>(1024 * 1024, static_cast<float>(version))};
  f.metadata["version"] = std::to_string(version);
  return f;
}

}  // namespace

TEST_CASE("write_file_atomically replaces the file and leaves no temporary behind") {
  const fs::path dir = maif::test::fresh_build_scratch("atomic_basic");
  write_file_atomically(dir / "a.txt", std::string_view("first"));
  write_file_atomically(dir / "a.txt", std::string_view("second, longer"));
  CHECK(maif::test::read_bytes(dir / "a.txt") == "second, longer");
  write_file_atomically(dir / "b.txt", std::string_view("fast"), FileSync::rename_only);
  CHECK(maif::test::read_bytes(dir / "b.txt") == "fast");
  CHECK(files_in(dir) == 2);
  CHECK_THROWS_WITH_AS(write_file_atomically(dir / "missing" / "c.txt", std::string_view("x")),
                       doctest::Contains("cannot write"), FileWriteError);
}

TEST_CASE("an AtomicFile abandoned before commit() leaves the old file as it was") {
  const fs::path dir = maif::test::fresh_build_scratch("atomic_abandon");
  write_file_atomically(dir / "out.csv", std::string_view("old"));
  {
    AtomicFile f(dir / "out.csv");
    std::ofstream(f.temporary()) << "half a ne";
    CHECK(f.temporary().parent_path() == dir);
    CHECK(f.temporary() != f.target());
  }  // an exception or early return: no commit
  CHECK(maif::test::read_bytes(dir / "out.csv") == "old");
  CHECK(files_in(dir) == 1);
  AtomicFile never_written(dir / "other.csv");
  CHECK_THROWS_AS(never_written.commit(), FileWriteError);
  CHECK_FALSE(fs::exists(dir / "other.csv"));
}

namespace {

ino_t inode_of(const std::string& path) {
  struct stat st {};
  REQUIRE(stat(path.c_str(), &st) == 0);
  return st.st_ino;
}

// Forks a writer that rewrites the 4 MB file (durably: fsync of file and directory) until killed.
pid_t start_rewriter(const std::string& target) {
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    try {
      for (int v = 1;; ++v) nets::write_safetensors(target, big_file(v));
    } catch (...) {
      _exit(1);
    }
  }
  return child;
}

// Kills the writer and checks that what the name holds is one whole version; returns that version.
int kill_and_check(pid_t child, const fs::path& dir, const std::string& target) {
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  CHECK(WIFSIGNALED(status));
  const nets::SafetensorsFile f = nets::read_safetensors(target);  // throws on a half file
  const int version = std::stoi(f.metadata.at("version"));
  CHECK(f.tensors.at("w").values.front() == static_cast<float>(version));
  CHECK(f.tensors.at("w").values.back() == static_cast<float>(version));
  for (const auto& e : fs::directory_iterator(dir))  // the killed writer's leftover has another name
    if (e.path().filename() != "weights.safetensors") fs::remove(e.path());
  return version;
}

}  // namespace

TEST_CASE("a writer killed at random moments never leaves a half file under the name") {
  const fs::path dir = maif::test::fresh_build_scratch("atomic_kill");
  const std::string target = (dir / "weights.safetensors").string();
  nets::write_safetensors(target, big_file(0));
  for (int trial = 0; trial < 12; ++trial) {  // kills at 3..80 ms: mid-write, mid-fsync or between files
    const pid_t child = start_rewriter(target);
    std::this_thread::sleep_for(std::chrono::milliseconds(3 + 7 * trial));
    kill_and_check(child, dir, target);
  }
  // A durable 4 MB write can take longer than the timed kills on a slow disk, so one more trial waits
  // until the writer has replaced the file (a new inode under the name), then kills it mid-way through
  // its next write: the name must hold a whole version the new writer wrote.
  const ino_t inode_before = inode_of(target);
  const pid_t child = start_rewriter(target);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (inode_of(target) == inode_before && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  CHECK(kill_and_check(child, dir, target) > 0);
  CHECK(inode_of(target) != inode_before);  // the writer did replace the file between kills
}
