#pragma once
// File helpers the format tests share: a fresh directory under the build tree, a whole file as bytes,
// and a substring check for one-line error messages.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace maif::test {

// MAIF_BINARY_DIR (a suite's compile definition, maif_add_doctest)/test_scratch/NAME, emptied and created.
inline std::filesystem::path fresh_build_scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(MAIF_BINARY_DIR) / "test_scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace maif::test
