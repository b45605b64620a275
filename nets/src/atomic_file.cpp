#include "maif/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

namespace maif {
namespace {

[[noreturn]] void fail(const std::filesystem::path& target, const std::string& why) {
  throw FileWriteError("cannot write '" + target.string() + "': " + why);
}

std::string errno_text() { return std::strerror(errno); }

// fsync of a file or directory opened read-only (Linux allows both).
bool sync_path(const std::filesystem::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// A name no other writer uses at the same time: pid and a per-process counter.
std::filesystem::path temporary_for(const std::filesystem::path& target, const std::string& suffix) {
  static std::atomic<unsigned long> counter{0};
  std::filesystem::path t = target;
  t += suffix.empty() ? ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) : suffix;
  return t;
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target, FileSync sync, const std::string& temporary_suffix)
    : target_(std::move(target)), temporary_(temporary_for(target_, temporary_suffix)), sync_(sync) {
  if (target_.filename().empty()) fail(target_, "not a file name");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove(temporary_, ec);  // best effort: the target is untouched either way
}

void AtomicFile::commit() {
  if (committed_) return;
  if (!std::filesystem::is_regular_file(temporary_)) fail(target_, "the temporary file was not written");
  if (sync_ == FileSync::durable && !sync_path(temporary_, O_RDONLY)) fail(target_, "flushing " + temporary_.string() + ": " + errno_text());
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) fail(target_, "rename: " + errno_text());
  committed_ = true;
  if (sync_ != FileSync::durable) return;
  // Makes the rename itself durable; failure here cannot leave a half file, so it is not an error.
  const std::filesystem::path dir = target_.parent_path().empty() ? "." : target_.parent_path();
  sync_path(dir, O_RDONLY | O_DIRECTORY);
}

void write_file_atomically(const std::filesystem::path& target, std::span<const std::byte> bytes, FileSync sync) {
  AtomicFile file(target, sync);
  const int fd = ::open(file.temporary().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(target, errno_text());
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? errno_text() : "no progress";
      ::close(fd);
      fail(target, why);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail(target, errno_text());
  file.commit();
}

void write_file_atomically(const std::filesystem::path& target, std::string_view text, FileSync sync) {
  write_file_atomically(target, std::as_bytes(std::span<const char>(text.data(), text.size())), sync);
}

}  // namespace maif
