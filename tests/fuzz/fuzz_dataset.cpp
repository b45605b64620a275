// libFuzzer target: a babbling dataset (nets/src/dataset.cpp) as the four files' contents.
// Input layout (fuzz_inputs.hpp): byte 0 = flags, then meta.json, q.npy, qdot.npy, images.npy, each
// preceded by its length as a little-endian uint32. Flag bit 0: replace meta.json's "sha256" by the
// true hash of the three arrays first, so that mutated arrays get past the checksum to the checks
// behind it. An accepted dataset must have arrays of the sizes its metadata claims and finite joints.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "fuzz_inputs.hpp"
#include "maif/nets/dataset.hpp"
#include "maif/nets/sha256.hpp"

using namespace maif::nets;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  maif::fuzz::Parts parts;
  if (!maif::fuzz::split_parts(data, size, 4, parts)) return 0;
  std::string meta(reinterpret_cast<const char*>(parts.items[0].data()), parts.items[0].size());
  if (parts.flags & 1) {
    Sha256 h;
    h.update(parts.items[1]);
    h.update(parts.items[2]);
    h.update(parts.items[3]);
    try {
      nlohmann::json j = nlohmann::json::parse(meta);
      if (j.is_object()) {
        j["sha256"] = h.finish_hex();
        meta = j.dump();
      }
    } catch (const nlohmann::json::exception&) {
    }
  }
  Dataset d;
  try {
    d = decode_dataset(meta, parts.items[1], parts.items[2], parts.items[3], "fuzz");
  } catch (const DatasetError&) {
    return 0;
  }
  FUZZ_REQUIRE(d.size() > 0 && d.height > 0 && d.width > 0);
  FUZZ_REQUIRE(d.q.size() == 7 * d.size() && d.qdot.size() == d.q.size());
  FUZZ_REQUIRE(d.images.size() == d.size() * d.image_size());
  FUZZ_REQUIRE(d.meta.at("samples").get<std::int64_t>() == static_cast<std::int64_t>(d.size()));
  for (float v : d.q) FUZZ_REQUIRE(std::isfinite(v));
  for (float v : d.qdot) FUZZ_REQUIRE(std::isfinite(v));
  return 0;
}
