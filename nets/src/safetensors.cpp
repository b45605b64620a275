#include "maif/nets/safetensors.hpp"

#include "maif/atomic_file.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

namespace maif::nets {

static_assert(std::endian::native == std::endian::little, "tensors are copied as little-endian bytes");

std::size_t Tensor::element_count() const {
  std::size_t n = 1;
  for (std::int64_t d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

std::vector<std::byte> encode_safetensors(const SafetensorsFile& file) {
  nlohmann::json header = nlohmann::json::object();
  std::uint64_t offset = 0;
  for (const auto& [name, t] : file.tensors) {  // std::map: sorted by name
    if (name == "__metadata__") throw SafetensorsError("safetensors: a tensor may not be named __metadata__");
    if (t.element_count() != t.values.size())
      throw SafetensorsError("safetensors: tensor " + name + " has " + std::to_string(t.values.size()) +
                             " values but its shape holds " + std::to_string(t.element_count()));
    const std::uint64_t bytes = 4 * t.values.size();
    header[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!file.metadata.empty()) header["__metadata__"] = file.metadata;
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  std::vector<std::byte> out(8 + text.size() + offset);
  const std::uint64_t n = text.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::byte>((n >> (8 * i)) & 0xff);
  std::memcpy(out.data() + 8, text.data(), text.size());
  std::byte* buffer = out.data() + 8 + text.size();
  for (const auto& [name, t] : file.tensors) {
    if (!t.values.empty()) std::memcpy(buffer, t.values.data(), 4 * t.values.size());  // data() may be null
    buffer += 4 * t.values.size();
  }
  return out;
}

void write_safetensors(const std::string& path, const SafetensorsFile& file) {
  const std::vector<std::byte> bytes = encode_safetensors(file);
  try {
    write_file_atomically(path, bytes);
  } catch (const FileWriteError& e) {
    throw SafetensorsError(std::string("safetensors: ") + e.what());
  }
}

SafetensorsFile decode_safetensors(const std::vector<std::byte>& bytes, const std::string& what) {
  const std::string where = "safetensors " + what + ": ";
  if (bytes.size() < 8) throw SafetensorsError(where + "truncated (shorter than the 8-byte header length)");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(bytes[i]) << (8 * i);
  if (n > safetensors_max_header_bytes)
    throw SafetensorsError(where + "header length " + std::to_string(n) + " exceeds the 100 MB limit");
  if (n > bytes.size() - 8)
    throw SafetensorsError(where + "truncated: header length " + std::to_string(n) + " but only " +
                           std::to_string(bytes.size() - 8) + " bytes follow");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(reinterpret_cast<const char*>(bytes.data()) + 8,
                                   reinterpret_cast<const char*>(bytes.data()) + 8 + n);
  } catch (const nlohmann::json::exception& e) {
    throw SafetensorsError(where + "header is not valid JSON (" + e.what() + ")");
  }
  if (!header.is_object()) throw SafetensorsError(where + "header is not a JSON object");
  const std::uint64_t buffer_size = bytes.size() - 8 - n;
  const std::byte* buffer = bytes.data() + 8 + n;

  SafetensorsFile file;
  struct Range {
    std::uint64_t begin, end;
    std::string name;
  };
  std::vector<Range> ranges;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) throw SafetensorsError(where + "__metadata__ is not an object");
      for (const auto& [key, value] : entry.items()) {
        if (!value.is_string()) throw SafetensorsError(where + "metadata value of '" + key + "' is not a string");
        file.metadata[key] = value.get<std::string>();
      }
      continue;
    }
    const std::string tensor = where + "tensor '" + name + "' ";
    if (!entry.is_object() || !entry.contains("dtype") || !entry.contains("shape") ||
        !entry.contains("data_offsets"))
      throw SafetensorsError(tensor + "needs dtype, shape and data_offsets");
    if (!entry["dtype"].is_string()) throw SafetensorsError(tensor + "has a non-string dtype");
    const std::string dtype = entry["dtype"].get<std::string>();
    if (dtype != "F32") throw SafetensorsError(tensor + "has dtype " + dtype + ", only F32 is supported");
    const auto& shape = entry["shape"];
    const auto& offsets = entry["data_offsets"];
    if (!shape.is_array()) throw SafetensorsError(tensor + "has a shape that is not an array");
    Tensor t;
    std::uint64_t count = 1;
    for (const auto& d : shape) {
      if (!d.is_number_unsigned()) throw SafetensorsError(tensor + "has a negative or non-integer dimension");
      const std::uint64_t dim = d.get<std::uint64_t>();
      if (dim != 0 && count > buffer_size / dim)
        throw SafetensorsError(tensor + "has a shape larger than the file");
      count *= dim;
      t.shape.push_back(static_cast<std::int64_t>(dim));
    }
    if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
        !offsets[1].is_number_unsigned())
      throw SafetensorsError(tensor + "data_offsets must be two non-negative integers");
    const std::uint64_t begin = offsets[0].get<std::uint64_t>(), end = offsets[1].get<std::uint64_t>();
    if (begin > end) throw SafetensorsError(tensor + "has data_offsets with begin > end");
    if (end > buffer_size)
      throw SafetensorsError(tensor + "data_offsets end " + std::to_string(end) + " past the buffer of " +
                             std::to_string(buffer_size) + " bytes (truncated file or lying header)");
    if (end - begin != 4 * count)
      throw SafetensorsError(tensor + "shape holds " + std::to_string(count) + " F32 values (" +
                             std::to_string(4 * count) + " bytes) but data_offsets span " +
                             std::to_string(end - begin) + " bytes");
    t.values.resize(count);
    if (count) std::memcpy(t.values.data(), buffer + begin, 4 * count);
    for (std::size_t i = 0; i < t.values.size(); ++i)
      if (!std::isfinite(t.values[i]))
        throw SafetensorsError(tensor + "holds a NaN or Inf at element " + std::to_string(i));
    ranges.push_back({begin, end, name});
    file.tensors.emplace(name, std::move(t));
  }
  std::sort(ranges.begin(), ranges.end(), [](const Range& a, const Range& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  std::uint64_t cursor = 0;
  for (const Range& r : ranges) {
    if (r.begin < cursor) throw SafetensorsError(where + "tensor '" + r.name + "' overlaps the previous tensor");
    if (r.begin > cursor) throw SafetensorsError(where + "gap in the buffer before tensor '" + r.name + "'");
    cursor = r.end;
  }
  if (cursor != buffer_size)
    throw SafetensorsError(where + "buffer has " + std::to_string(buffer_size - cursor) +
                           " bytes not covered by any tensor");
  return file;
}

SafetensorsFile read_safetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SafetensorsError("safetensors: cannot open " + path);
  in.seekg(0, std::ios::end);
  std::vector<std::byte> bytes(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw SafetensorsError("safetensors: error reading " + path);
  return decode_safetensors(bytes, path);
}

}  // namespace maif::nets
