#include "golden_format.hpp"

#include <cstring>

namespace maif::golden {

std::uint32_t float_bits(float f) {
  std::uint32_t w;
  std::memcpy(&w, &f, sizeof w);
  return w;
}

float bits_float(std::uint32_t w) {
  float f;
  std::memcpy(&f, &w, sizeof f);
  return f;
}

bool WordReader::read(std::uint32_t& w) {
  unsigned char b[4];
  if (failed_ || std::fread(b, 1, 4, file_) != 4) {
    failed_ = true;
    return false;
  }
  crc_ = crc32_update(crc_, b, 4);
  w = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
  ++words_;
  return true;
}

bool WordReader::read_float(float& f) {
  std::uint32_t w = 0;
  if (!read(w)) return false;
  f = bits_float(w);
  return true;
}

bool WordReader::read_floats(float* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!read_float(out[i])) return false;
  return true;
}

void WordWriter::write(std::uint32_t w) {
  const unsigned char b[4] = {static_cast<unsigned char>(w), static_cast<unsigned char>(w >> 8),
                              static_cast<unsigned char>(w >> 16), static_cast<unsigned char>(w >> 24)};
  crc_ = crc32_update(crc_, b, 4);
  if (std::fwrite(b, 1, 4, file_) != 4) failed_ = true;
}

const char* read_trailer(WordReader& in, std::FILE* f) {
  const std::uint32_t crc_before = in.crc();
  std::uint32_t end = 0, crc = 0;
  if (!in.read(end) || !in.read(crc)) return "truncated before the trailer";
  if (end != trailer_magic) return "no GEND trailer";
  // The CRC covers everything before the CRC word, the trailer magic included.
  const unsigned char end_bytes[4] = {static_cast<unsigned char>(end), static_cast<unsigned char>(end >> 8),
                                      static_cast<unsigned char>(end >> 16), static_cast<unsigned char>(end >> 24)};
  if (crc32_update(crc_before, end_bytes, 4) != crc) return "CRC-32 mismatch: the file is corrupt";
  unsigned char extra = 0;
  if (std::fread(&extra, 1, 1, f) == 1) return "bytes after the trailer";
  return nullptr;
}

bool read_hash(WordReader& in, char (&hex)[hash_words * 4 + 1]) {
  for (std::size_t i = 0; i < hash_words; ++i) {
    std::uint32_t w = 0;
    if (!in.read(w)) return false;
    for (int b = 0; b < 4; ++b) hex[4 * i + b] = static_cast<char>((w >> (8 * b)) & 0xffu);
  }
  hex[hash_words * 4] = '\0';
  return true;
}

std::uint32_t peek_controller(const char* path) {
  std::FILE* f = std::fopen(path, "rb");
  if (!f) return 0;
  WordReader in(f);
  std::uint32_t w[4] = {};
  bool ok = true;
  for (std::uint32_t& x : w) ok = ok && in.read(x);
  std::fclose(f);
  return ok && w[0] == magic_0 && w[1] == magic_1 ? w[3] : 0;
}

}  // namespace maif::golden
