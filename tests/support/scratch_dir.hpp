#pragma once
// A per-process scratch path under the system's temporary directory: ctest runs test processes in
// parallel, and two CI runs may share one machine, so no test writes to a fixed /tmp name.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace maif::test {

inline std::filesystem::path scratch_dir(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

}  // namespace maif::test
