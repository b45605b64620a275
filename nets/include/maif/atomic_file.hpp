#pragma once
// Writing a file so that a kill never leaves a half file under its name. The bytes go to a temporary
// file in the target's directory (the same file system, so the rename is atomic), which is flushed to
// disk and then renamed over the target; the directory is flushed too. A reader therefore sees the old
// file, no file, or the complete new one. A killed writer leaves at most "<name>.partial-<pid>-<n>"
// next to the target, a name no reader of the project opens.
//
// Every file the tools write goes through here: datasets and weights (nets), generated headers
// (codegen), traces, summaries, plots and frames (app; the plant's PNG writer is handed the temporary
// path). The kernel writes no files and the plant does not depend on this.
//
// Against a kill of the writer the rename is enough; the flushes (fsync, ~4 ms per file here) also
// survive a power cut. Weights, checkpoints, datasets and headers are flushed; the many small files of a
// run (camera frames, plots) may skip it with FileSync::rename_only.
#include <cstddef>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace maif {

enum class FileSync { durable, rename_only };

struct FileWriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One file being written: write to temporary(), then commit(). Destroyed without commit() (an exception,
// a failed write), it removes the temporary file and leaves the target as it was.
class AtomicFile {
 public:
  // temporary_suffix: the temporary file is target + suffix; empty: a unique ".partial-<pid>-<n>".
  explicit AtomicFile(std::filesystem::path target, FileSync sync = FileSync::durable,
                      const std::string& temporary_suffix = "");
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return temporary_; }

  // Flushes the temporary file to disk (FileSync::durable) and renames it to target(). Throws FileWriteError naming the
  // target if the temporary file is missing or the flush or rename fails.
  void commit();

 private:
  std::filesystem::path target_, temporary_;
  FileSync sync_;
  bool committed_ = false;
};

// The whole file at once. Throws FileWriteError with the path and the reason.
void write_file_atomically(const std::filesystem::path& target, std::span<const std::byte> bytes,
                           FileSync sync = FileSync::durable);
void write_file_atomically(const std::filesystem::path& target, std::string_view text,
                           FileSync sync = FileSync::durable);

}  // namespace maif
