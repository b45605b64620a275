// libFuzzer target: safetensors files (nets/src/safetensors.cpp) and, on what decodes, the model and
// checkpoint readers (nets/src/model_io.cpp) for the small fuzz architecture and for the named ones.
// Accepted files must re-encode to a file that decodes to the same tensors and metadata, and an
// accepted model must hold finite normalisation constants and a non-negative training state.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_architecture.hpp"
#include "fuzz_check.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/safetensors.hpp"

namespace {

using namespace maif::nets;

void check_model(const TrainedModel& m) {
  const Normalisation& n = m.normalisation;
  for (std::size_t k = 0; k < 7; ++k) {
    FUZZ_REQUIRE(std::isfinite(n.q_mean[k]));
    FUZZ_REQUIRE(std::isfinite(n.q_std[k]) && n.q_std[k] > 0);
    FUZZ_REQUIRE(std::isfinite(n.sigma_q[k]));
  }
  FUZZ_REQUIRE(std::isfinite(n.image_mean));
  FUZZ_REQUIRE(std::isfinite(n.image_std) && n.image_std > 0);
  FUZZ_REQUIRE(n.sigma_v.size() == m.model.arch.image_size());
}

void read_models(const SafetensorsFile& f, const Architecture* arch) {
  try {
    check_model(model_from_safetensors(f, "fuzz", arch));
  } catch (const SafetensorsError&) {
  }
  try {
    const Checkpoint c = checkpoint_from_safetensors(f, "fuzz", arch);
    check_model(c.trained);
    FUZZ_REQUIRE(c.epochs_done >= 0);
    FUZZ_REQUIRE(c.adam.steps >= 0);
  } catch (const SafetensorsError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::byte> bytes(reinterpret_cast<const std::byte*>(data),
                                     reinterpret_cast<const std::byte*>(data) + size);
  SafetensorsFile f;
  try {
    f = decode_safetensors(bytes, "fuzz");
  } catch (const SafetensorsError&) {
    return 0;
  }
  for (const auto& [name, t] : f.tensors) {
    FUZZ_REQUIRE(t.values.size() == t.element_count());
    for (float v : t.values) FUZZ_REQUIRE(std::isfinite(v));
  }
  const SafetensorsFile again = decode_safetensors(encode_safetensors(f), "fuzz re-encoded");
  FUZZ_REQUIRE(again.metadata == f.metadata);
  FUZZ_REQUIRE(again.tensors.size() == f.tensors.size());
  for (const auto& [name, t] : f.tensors) {
    const auto it = again.tensors.find(name);
    FUZZ_REQUIRE(it != again.tensors.end());
    FUZZ_REQUIRE(it->second.shape == t.shape && it->second.values == t.values);
  }
  static constexpr Architecture arch = maif::fuzz::fuzz_architecture();
  read_models(f, &arch);
  read_models(f, nullptr);
  return 0;
}
