#pragma once
// The golden-trace file format, version 1 (data/golden/README.md has the same description for users).
//
// A golden file records one controller run through the C interface (maif/maif.h): the inputs of every
// step (sensors, goal, camera frames, goal images) and the outputs the kernel gave for them. Replaying
// the inputs must give the same output bits. The file is a sequence of 32-bit little-endian words
// (floats as their IEEE binary32 bits), so it reads the same on every target:
//
//   header   "MAIFGOLD" (2 words) | version (= 1) | controller (1 PAIF, 2 BPC, 3 MAIF; 4-6 their Q15.16
//            forms, golden_fixed.hpp and golden_maif_fixed.hpp, whose layouts differ where they say)
//            | model SHA-256 as 64 ASCII hex digits (16 words; all zero for PAIF and BPC)
//            | steps | image_size (MAIF: H*W, else 0) | warm_up iterations (MAIF, else 0)
//            | P = parameter word count | P words: the controller's maif_X_params, field by field in
//            the order maif.h declares them (floats as bits, ints as int32)
//            | limits: tau_max[7], dtau_max[7]
//   start    sensors q[7], qdot[7]; MAIF: a flag word (1: an initial camera frame follows, for the
//            encoders and the warm-up) and that frame (image_size words)
//   steps    per step, inputs: q[7], qdot[7], goal[7], flags, then the frames the flags announce:
//              bit 0  a camera frame is passed this step (the latest one)
//              bit 1  a new frame follows here (image_size words) and new_frame = 1
//              bit 2  a goal image is passed this step (the latest one)
//              bit 3  a new goal image follows here (image_size words)
//            outputs: torque[7], fault word, free energy; MAIF also mu[7], mu_prime[7], image_error,
//            goal_image_error, visual_updated
//   trailer  "GEND" | CRC-32 (IEEE 802.3, the zlib one) of every byte before it
//
// A reader refuses, with a one-line reason: a short file (truncated), another magic, another version,
// an unknown controller, a parameter count that is not this version's, a model hash that is not the
// linked model's, a flag with unknown bits, a frame announced before any exists, a missing trailer or
// a CRC that does not match. Nothing here allocates; the reader streams (it never holds the file).
#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace maif::golden {

inline constexpr std::uint32_t format_version = 1;
inline constexpr std::uint32_t magic_0 = 0x4649414du;  // "MAIF"
inline constexpr std::uint32_t magic_1 = 0x444c4f47u;  // "GOLD"
inline constexpr std::uint32_t trailer_magic = 0x444e4547u;  // "GEND"
inline constexpr std::size_t hash_words = 16;
inline constexpr std::uint32_t max_warm_up = 10000;  // MAIF start-up iterations a file may ask for

// 4, 5 and 6: the Q15.16 kernels, every real as its raw Q-format integer (golden_fixed.hpp; the MAIF's,
// over the fixture32_q16 model, golden_maif_fixed.hpp).
enum class Controller : std::uint32_t { paif = 1, bpc = 2, maif = 3, paif_q16 = 4, bpc_q16 = 5, maif_q16 = 6 };

inline constexpr std::uint32_t flag_image = 1u, flag_new_frame = 2u, flag_goal_image = 4u, flag_new_goal_image = 8u;
inline constexpr std::uint32_t known_flags = 15u;

inline constexpr std::size_t paif_param_words = 4 * 7 + 4;
inline constexpr std::size_t bpc_param_words = 2 * 7 + 2;
inline constexpr std::size_t maif_param_words = 3 + 7 + 1 + 2 + 1 + 1 + 3 * 7 + 3 + 1;

// CRC-32 (reflected polynomial 0xEDB88320), bitwise: no table in RAM or flash.
inline std::uint32_t crc32_update(std::uint32_t crc, const unsigned char* bytes, std::size_t n) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= bytes[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::uint32_t float_bits(float f);
float bits_float(std::uint32_t w);

// Reads words from a FILE, little-endian, with the CRC of everything read so far.
class WordReader {
 public:
  explicit WordReader(std::FILE* f) : file_(f) {}
  // False at the end of the file (a truncated file): then failed() stays true.
  bool read(std::uint32_t& w);
  bool read_float(float& f);
  bool read_floats(float* out, std::size_t n);
  std::uint32_t crc() const { return crc_; }
  std::size_t words() const { return words_; }
  bool failed() const { return failed_; }

 private:
  std::FILE* file_;
  std::uint32_t crc_ = 0;
  std::size_t words_ = 0;
  bool failed_ = false;
};

// The header's model hash field (hash_words words, 4 characters each, the first in the low byte) as a
// NUL-terminated string of its 64 characters. False if the file ends first.
bool read_hash(WordReader& in, char (&hex)[hash_words * 4 + 1]);

// The controller word of the golden file at `path`, or 0 if it cannot be opened or does not start with
// the magic: readers pick the replay by it (MAIF-Q16 traces have their own, golden_maif_fixed.hpp).
std::uint32_t peek_controller(const char* path);

// After the last step: the "GEND" word, the CRC-32 of every byte before the CRC word, and nothing
// after it. nullptr when so, else a one-line reason.
const char* read_trailer(WordReader& in, std::FILE* f);

// Writes words to a FILE, little-endian, keeping the CRC.
class WordWriter {
 public:
  explicit WordWriter(std::FILE* f) : file_(f) {}
  void write(std::uint32_t w);
  void write_float(float f) { write(float_bits(f)); }
  void write_floats(const float* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) write_float(v[i]);
  }
  std::uint32_t crc() const { return crc_; }
  bool failed() const { return failed_; }

 private:
  std::FILE* file_;
  std::uint32_t crc_ = 0;
  bool failed_ = false;
};

}  // namespace maif::golden
