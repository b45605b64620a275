#pragma once
// A small architecture with the same structure as mvae128 (conv encoder, FC + transposed-conv
// decoder) at 32x32, so that gradient checks and training runs stay fast.
#include "maif/nets/architecture.hpp"

namespace maif::nets::test {

constexpr Architecture tiny_architecture() {
  constexpr Activation R = Activation::relu, I = Activation::identity;
  const Shape3 latent{1, 4, 4};
  Architecture a{"tiny32", 32, 32, latent, {}, {}, {}, {}};
  a.visual_encoder = NetworkBuilder("enc_v", {1, 32, 32}).conv(4, 4, 2, 1, R).conv(8, 4, 2, 1, R).fc({2, 4, 4}, I).net;
  a.proprio_encoder = NetworkBuilder("enc_q", {7, 1, 1}).fc({32, 1, 1}, R).fc(latent, I).net;
  a.visual_decoder =
      NetworkBuilder("dec_v", latent).fc({8, 8, 8}, R).conv_t(4, 4, 2, 1, R).conv_t(1, 4, 2, 1, I).net;
  a.proprio_decoder = NetworkBuilder("dec_q", latent).fc({32, 1, 1}, R).fc({7, 1, 1}, I).net;
  return a;
}
static_assert(architecture_is_consistent(tiny_architecture()));

// The same with the precision fusion: the joint encoder takes the noise std as an 8th input and gives
// mu_q and logvar_q.
constexpr Architecture tiny_precision_architecture() {
  constexpr Activation R = Activation::relu, I = Activation::identity;
  Architecture a = tiny_architecture();
  a.name = "tiny32p";
  a.fusion = Fusion::precision;
  a.proprio_encoder = NetworkBuilder("enc_q", {8, 1, 1}).fc({32, 1, 1}, R).fc({2, 4, 4}, I).net;
  return a;
}
static_assert(architecture_is_consistent(tiny_precision_architecture()));
// The noise-aware precision fusion: mu_q, logvar_q and logscale_q.
constexpr Architecture tiny_precision_noise_architecture() { return noise_aware(tiny_precision_architecture(), "tiny32pn"); }
static_assert(architecture_is_consistent(tiny_precision_noise_architecture()));

// The sensor-only precision fusion: the same shapes as tiny32p, the second block logscale_q.
constexpr Architecture tiny_precision_sensor_architecture() { return sensor_only(tiny_precision_architecture(), "tiny32ps"); }
static_assert(!architecture_is_consistent([] {  // a precision model's joint encoder needs the 8th input
  Architecture a = tiny_precision_architecture();
  a.proprio_encoder = tiny_architecture().proprio_encoder;
  return a;
}()));

}  // namespace maif::nets::test
