// libFuzzer target: .npy files (nets/src/npy.cpp). An accepted file must hold exactly the bytes its
// shape and dtype need, and re-encoding its array must decode to the same array.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "fuzz_check.hpp"
#include "maif/nets/npy.hpp"

using namespace maif::nets;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(data),
                                     reinterpret_cast<const std::byte*>(data) + size);
  NpyArray a;
  try {
    a = decode_npy(bytes, "fuzz");
  } catch (const NpyError&) {
    return 0;
  }
  // The element count without wrap-around: a shape whose product overflows must have been rejected.
  bool empty = false;
  for (std::int64_t d : a.shape) {
    FUZZ_REQUIRE(d >= 0);
    empty |= d == 0;
  }
  unsigned __int128 count = empty ? 0 : 1;
  for (std::int64_t d : a.shape) {
    if (empty) break;
    count *= static_cast<unsigned __int128>(d);
    FUZZ_REQUIRE(count <= std::numeric_limits<std::size_t>::max());
  }
  const std::size_t element = a.type == NpyType::float32 ? 4 : 1;
  FUZZ_REQUIRE(count * element == a.data.size());
  const NpyArray again = decode_npy(encode_npy(a.type, a.shape, a.data.data(), a.data.size()), "fuzz re-encoded");
  FUZZ_REQUIRE(again.type == a.type && again.shape == a.shape && again.data == a.data);
  return 0;
}
