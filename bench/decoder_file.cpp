#include "decoder_file.hpp"

#include <cstdint>
#include <stdexcept>

#include "maif/nets/sha256.hpp"

namespace maif::bench {

namespace {
std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ',';
    s += std::to_string(shape[i]);
  }
  return s + "]";
}
}  // namespace

nets::SafetensorsFile open_decoder_file(const nets::Architecture& arch, const std::string& path,
                                        const std::string& expected_sha256, const std::string& what) {
  if (!expected_sha256.empty()) {
    const std::string sha = nets::sha256_file_hex(path);
    if (sha != expected_sha256)
      throw std::runtime_error(what + ": SHA-256 " + sha + ", the generated model header was made from " +
                               expected_sha256);
  }
  nets::SafetensorsFile file = nets::read_safetensors(path);
  const auto named = file.metadata.find("architecture");
  if (named == file.metadata.end() || named->second != arch.name)
    throw std::runtime_error(what + ": architecture '" + (named == file.metadata.end() ? "" : named->second) +
                             "', expected '" + std::string(arch.name) + "'");
  return file;
}

const std::vector<float>& decoder_tensor(const nets::SafetensorsFile& file, const std::string& name,
                                         const nets::LayerDesc& d, bool bias, const std::string& what) {
  const auto it = file.tensors.find(name);
  if (it == file.tensors.end()) throw std::runtime_error(what + ": no tensor " + name);
  std::vector<std::int64_t> expected{static_cast<std::int64_t>(d.bias_count())};
  if (!bias) {
    const auto shape4 = d.weight_shape();
    expected.assign(shape4.begin(), shape4.begin() + d.weight_rank());
  }
  if (it->second.shape != expected)
    throw std::runtime_error(what + ": " + name + " has shape " + shape_text(it->second.shape) +
                             ", the architecture gives " + shape_text(expected));
  return it->second.values;
}

}  // namespace maif::bench
