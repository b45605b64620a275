#include "maif/nets/npy.hpp"

#include "maif/atomic_file.hpp"

#include <cstring>
#include <fstream>
#include <iterator>

namespace maif::nets {
namespace {

const char magic[] = "\x93NUMPY";

std::string descr_of(NpyType t) { return t == NpyType::float32 ? "<f4" : "|u1"; }
std::size_t element_bytes(NpyType t) { return t == NpyType::float32 ? 4 : 1; }

// Finds `'key':` in the header dict and returns the position just after the colon.
std::size_t find_key(const std::string& h, const std::string& key, const std::string& what) {
  const std::size_t at = h.find("'" + key + "'");
  if (at == std::string::npos) throw NpyError(what + ": npy header has no '" + key + "' entry");
  const std::size_t colon = h.find(':', at);
  if (colon == std::string::npos) throw NpyError(what + ": npy header entry '" + key + "' is malformed");
  return colon + 1;
}

std::size_t skip_spaces(const std::string& h, std::size_t i) {
  while (i < h.size() && h[i] == ' ') ++i;
  return i;
}

}  // namespace

std::size_t NpyArray::element_count() const {
  std::size_t n = 1;
  for (std::int64_t d : shape) n *= static_cast<std::size_t>(d);
  return n;
}

std::vector<std::byte> encode_npy(NpyType type, const std::vector<std::int64_t>& shape, const void* data,
                                  std::size_t bytes) {
  std::string dims;  // numpy's repr of a tuple: "(N,)" for one dimension, "(N, 7)" otherwise
  for (std::size_t i = 0; i < shape.size(); ++i) dims += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";
  std::string header = "{'descr': '" + descr_of(type) + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const std::size_t unpadded = 10 + header.size() + 1;  // magic+version+len, header, '\n'
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::vector<std::byte> out(10 + header.size() + bytes);
  std::memcpy(out.data(), magic, 6);
  out[6] = std::byte{1};
  out[7] = std::byte{0};
  out[8] = static_cast<std::byte>(header.size() & 0xff);
  out[9] = static_cast<std::byte>(header.size() >> 8);
  std::memcpy(out.data() + 10, header.data(), header.size());
  if (bytes) std::memcpy(out.data() + 10 + header.size(), data, bytes);
  return out;
}

void write_npy(const std::string& path, NpyType type, const std::vector<std::int64_t>& shape, const void* data,
               std::size_t bytes) {
  const std::vector<std::byte> file = encode_npy(type, shape, data, bytes);
  try {
    write_file_atomically(path, file);
  } catch (const FileWriteError& e) {
    throw NpyError(e.what());
  }
}

NpyHeader parse_npy(const std::vector<std::byte>& file, const std::string& what) {
  if (file.size() < 10 || std::memcmp(file.data(), magic, 6) != 0)
    throw NpyError(what + ": not an .npy file (bad magic)");
  const int major = static_cast<int>(file[6]);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<std::size_t>(file[8]) | (static_cast<std::size_t>(file[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (file.size() < 12) throw NpyError(what + ": truncated npy header");
    header_len = 0;
    for (int i = 0; i < 4; ++i) header_len |= static_cast<std::size_t>(file[8 + i]) << (8 * i);
    header_start = 12;
  } else {
    throw NpyError(what + ": unsupported npy format version " + std::to_string(major));
  }
  if (header_start + header_len > file.size()) throw NpyError(what + ": truncated npy header");
  const std::string h(reinterpret_cast<const char*>(file.data()) + header_start, header_len);
  if (h.empty() || h.front() != '{' || h.find('}') == std::string::npos)
    throw NpyError(what + ": malformed npy header");

  NpyHeader a;
  std::size_t i = skip_spaces(h, find_key(h, "descr", what));
  const std::size_t end = h.find('\'', i + 1);
  if (i >= h.size() || h[i] != '\'' || end == std::string::npos) throw NpyError(what + ": malformed npy descr");
  const std::string descr = h.substr(i + 1, end - i - 1);
  if (descr == "<f4") a.type = NpyType::float32;
  else if (descr == "|u1" || descr == "<u1" || descr == "u1") a.type = NpyType::uint8;
  else throw NpyError(what + ": unsupported npy dtype '" + descr + "' (need '<f4' or '|u1')");

  i = skip_spaces(h, find_key(h, "fortran_order", what));
  if (h.compare(i, 5, "False") != 0) throw NpyError(what + ": Fortran-ordered npy arrays are not supported");

  i = skip_spaces(h, find_key(h, "shape", what));
  const std::size_t close = h.find(')', i);
  if (i >= h.size() || h[i] != '(' || close == std::string::npos) throw NpyError(what + ": malformed npy shape");
  std::size_t p = i + 1;
  while (p < close) {
    p = skip_spaces(h, p);
    if (p >= close) break;
    std::size_t digits = p;
    while (digits < close && h[digits] >= '0' && h[digits] <= '9') ++digits;
    if (digits == p || digits - p > 15) throw NpyError(what + ": malformed npy shape");
    a.shape.push_back(std::stoll(h.substr(p, digits - p)));
    p = skip_spaces(h, digits);
    if (p < close && h[p] != ',') throw NpyError(what + ": malformed npy shape");
    ++p;
  }
  const std::size_t data_start = header_start + header_len;
  // The element count, checked against the file before it can wrap around: a shape such as
  // (2**32, 2**32) must not pass as 0 elements (found by fuzz_npy).
  const std::size_t available = file.size() - data_start;
  bool empty = false;
  for (std::int64_t d : a.shape) empty |= d == 0;
  std::size_t count = 1;
  for (std::int64_t d : a.shape) {
    const auto dim = static_cast<std::size_t>(d);
    if (!empty && count > available / element_bytes(a.type) / dim)
      throw NpyError(what + ": npy shape holds more elements than the file's " + std::to_string(available) +
                     " data bytes (truncated)");
    count *= empty ? 1 : dim;
  }
  if (empty) count = 0;
  const std::size_t expected = count * element_bytes(a.type);
  if (file.size() - data_start != expected)
    throw NpyError(what + ": npy data is " + std::to_string(file.size() - data_start) + " bytes, shape needs " +
                   std::to_string(expected) + (file.size() - data_start < expected ? " (truncated)" : " (trailing bytes)"));
  a.data_offset = data_start;
  return a;
}

NpyArray decode_npy(const std::vector<std::byte>& file, const std::string& what) {
  const NpyHeader h = parse_npy(file, what);
  NpyArray a{h.type, h.shape, {}};
  a.data.assign(file.begin() + static_cast<std::ptrdiff_t>(h.data_offset), file.end());
  return a;
}

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw NpyError("cannot open " + path);
  std::vector<std::byte> file;
  in.seekg(0, std::ios::end);
  file.resize(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(file.data()), static_cast<std::streamsize>(file.size()));
  if (!in) throw NpyError("error reading " + path);
  return decode_npy(file, path);
}

}  // namespace maif::nets
