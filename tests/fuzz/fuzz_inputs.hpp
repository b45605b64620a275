#pragma once
// Several files in one fuzzer input: a flags byte, then each part as a little-endian uint32 length
// followed by that many bytes. join_parts writes it (the seed generator), split_parts reads it (the
// targets; false when the input is too short for its lengths, so the mutator soon learns the layout).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace maif::fuzz {

struct Parts {
  std::uint8_t flags = 0;
  std::vector<std::vector<std::byte>> items;
};

inline bool split_parts(const std::uint8_t* data, std::size_t size, std::size_t count, Parts& out) {
  if (size < 1) return false;
  out.flags = data[0];
  std::size_t at = 1;
  out.items.clear();
  for (std::size_t i = 0; i < count; ++i) {
    if (size - at < 4) return false;
    const std::uint32_t n = static_cast<std::uint32_t>(data[at]) | static_cast<std::uint32_t>(data[at + 1]) << 8 |
                            static_cast<std::uint32_t>(data[at + 2]) << 16 |
                            static_cast<std::uint32_t>(data[at + 3]) << 24;
    at += 4;
    if (n > size - at) return false;
    const auto* p = reinterpret_cast<const std::byte*>(data + at);
    out.items.emplace_back(p, p + n);
    at += n;
  }
  return true;
}

inline std::vector<std::byte> join_parts(std::uint8_t flags, const std::vector<std::vector<std::byte>>& items) {
  std::vector<std::byte> out{static_cast<std::byte>(flags)};
  for (const auto& item : items) {
    const auto n = static_cast<std::uint32_t>(item.size());
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::byte>((n >> (8 * k)) & 0xff));
    out.insert(out.end(), item.begin(), item.end());
  }
  return out;
}

}  // namespace maif::fuzz
