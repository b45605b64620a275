#pragma once
// The smallest architecture with mvae128's structure (conv encoder; FC + transposed-conv image decoder)
// at 8x8, so that whole model and checkpoint files fit in a few kilobytes of fuzzer input.
#include "maif/nets/architecture.hpp"

namespace maif::fuzz {

constexpr nets::Architecture fuzz_architecture() {
  using nets::Activation;
  using nets::NetworkBuilder;
  constexpr Activation R = Activation::relu, I = Activation::identity;
  const nets::Shape3 latent{1, 2, 2};
  nets::Architecture a{"fuzz8", 8, 8, latent, {}, {}, {}, {}};
  a.visual_encoder = NetworkBuilder("enc_v", {1, 8, 8}).conv(2, 4, 2, 1, R).fc({2, 2, 2}, I).net;
  a.proprio_encoder = NetworkBuilder("enc_q", {7, 1, 1}).fc({4, 1, 1}, R).fc(latent, I).net;
  a.visual_decoder = NetworkBuilder("dec_v", latent).fc({2, 4, 4}, R).conv_t(1, 4, 2, 1, I).net;
  a.proprio_decoder = NetworkBuilder("dec_q", latent).fc({4, 1, 1}, R).fc({7, 1, 1}, I).net;
  return a;
}
static_assert(nets::architecture_is_consistent(fuzz_architecture()));

}  // namespace maif::fuzz
