#pragma once
// The MVAE architecture, written once: every layer's kind, channels, spatial sizes, kernel, stride,
// padding and activation, for the four networks (visual encoder, proprioceptive encoder, visual
// decoder, proprioceptive decoder) and the latent shape, in the kernel's layer vocabulary
// (maif/kernel/layer_desc.hpp). The trainer builds its layers from it and the codegen checks tensor
// shapes against it; the generated model headers carry their own layer descriptions, so the kernel
// never needs this file.
//
// Freestanding on purpose: only <array>, <cstddef>, <cstdint>, <string_view> and the layer vocabulary;
// no heap, no exceptions, everything constexpr.
//
// Data layout conventions (shared with the safetensors files and PyTorch):
// - Activations of one sample are CHW, contiguous, channel-major.
// - Fully connected weight [out, in] (row-major), bias [out]; the output may be given a (C,H,W) shape,
//   which is a reshape of the flat output (PyTorch's `view`).
// - Conv2d weight [out_c, in_c, k, k], ConvTranspose2d weight [in_c, out_c, k, k] (as PyTorch), bias
//   [out_c]. Pools have no parameters.
// - Encoders, by the architecture's Fusion:
//   sum (the paper's): the proprioceptive encoder maps normalised joints to mu_q (latent size); the
//     visual encoder maps the normalised image to 2 x latent size values: mu_v first, then
//     log-variance. z = mu_q + mu_v (+ exp(logvar/2) * eps when training with reparameterisation).
//   precision (ours, a product of two Gaussian experts): the proprioceptive encoder maps the
//     normalised joints and, as an 8th input, the joint sensors' noise std in rad that the caller
//     knows (0 for clean sensors) to [mu_q; logvar_q]; the visual encoder as above. Per latent value
//     z = w mu_q + (1 - w) mu_v with w = 1 / (1 + exp(logvar_q - logvar_v)): each modality weighs by
//     its precision, and one modality alone gives its own mu, in the same latent space as the fused
//     z (the sum gives a missing modality's share as 0, so the decoders see three kinds of z).
// - Decoders: the visual decoder predicts pixel intensities in [0,1] units (not normalised), the
//   proprioceptive decoder predicts normalised joints ((q - mean) / std per joint).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maif/kernel/layer_desc.hpp"

namespace maif::nets {

// The layer vocabulary is the kernel's (maif/kernel/layer_desc.hpp, dependency-free): the trainer
// builds on it, the kernel never includes nets/.
using kernel::Activation;
using kernel::LayerDesc;
using kernel::LayerKind;
using kernel::Shape3;

inline constexpr std::size_t max_layers_per_network = 12;

struct NetworkDesc {
  std::string_view name;  // tensor-name prefix: "enc_v", "enc_q", "dec_v", "dec_q"
  std::array<LayerDesc, max_layers_per_network> layers{};
  std::size_t count = 0;

  constexpr const LayerDesc& operator[](std::size_t i) const { return layers[i]; }
  constexpr Shape3 input() const { return layers[0].in; }
  constexpr Shape3 output() const { return layers[count - 1].out; }
  constexpr std::uint64_t multiply_adds() const {
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < count; ++i) total += layers[i].multiply_adds();
    return total;
  }
  constexpr std::size_t parameter_count() const {
    std::size_t total = 0;
    for (std::size_t i = 0; i < count; ++i) total += layers[i].weight_count() + layers[i].bias_count();
    return total;
  }
  constexpr std::size_t max_activation_size() const {
    std::size_t m = input().size();
    for (std::size_t i = 0; i < count; ++i) m = layers[i].out.size() > m ? layers[i].out.size() : m;
    return m;
  }
};

inline constexpr int joint_count = 7;

// How the two encoders' outputs form z (see the layout conventions above). precision_noise is the
// precision fusion with the joint expert's variance split into what the network sees and what the
// sensor noise adds: the joint encoder gives [mu_q; logvar_q; logscale_q] and
//   var_q = exp(logvar_q) + sd^2 exp(logscale_q)      sd = the joint sensors' noise std (its 8th input)
// so that a clean reading (sd 0) keeps its own variance however smooth the network is in sd (with one
// log-variance output, a ReLU network gave the same variance at sd 0 and 0.01: mvae128p, README).
// precision_sensor keeps only the sensor's share: the joint encoder gives [mu_q; logscale_q] and
//   var_q = sd^2 exp(logscale_q) + exp(-30)
// so that a clean reading gets all the weight (w = 1 to rounding: z from both is z from the joints)
// and the image counts only in proportion to the noise the joints are said to have.
enum class Fusion : std::uint8_t { sum, precision, precision_noise, precision_sensor };

// The joint expert's log-variance floor of the sensor-only fusion (above): its variance at sd 0.
inline constexpr double sensor_fusion_logvar_floor = -30.0;

struct Architecture {
  std::string_view name;
  int image_height = 0, image_width = 0;
  Shape3 latent{};
  NetworkDesc visual_encoder, proprio_encoder, visual_decoder, proprio_decoder;
  Fusion fusion = Fusion::sum;

  constexpr std::size_t latent_size() const { return latent.size(); }
  // The proprioceptive encoder's input: the joints, and for precision fusion the sensor noise std.
  constexpr bool precision_fused() const { return fusion != Fusion::sum; }
  constexpr std::size_t proprio_input_size() const { return joint_count + (precision_fused() ? 1 : 0); }
  constexpr std::size_t proprio_output_size() const {
    return (fusion == Fusion::precision_noise ? 3 : precision_fused() ? 2 : 1) * latent_size();
  }
  constexpr std::size_t image_size() const {
    return static_cast<std::size_t>(image_height) * image_width;
  }
  // What the MAIF step runs forward every control period.
  constexpr std::uint64_t decoder_multiply_adds() const {
    return visual_decoder.multiply_adds() + proprio_decoder.multiply_adds();
  }
  constexpr std::uint64_t encoder_multiply_adds() const {
    return visual_encoder.multiply_adds() + proprio_encoder.multiply_adds();
  }
};

// ---- builders (constexpr helpers that compute output sizes so that each shape is written once) ----

constexpr LayerDesc fc(Shape3 in, Shape3 out, Activation a) {
  return {LayerKind::fully_connected, in, out, 1, 1, 0, a};
}
constexpr LayerDesc conv(Shape3 in, int out_c, int k, int s, int p, Activation a) {
  return {LayerKind::conv2d, in, Shape3{out_c, (in.h + 2 * p - k) / s + 1, (in.w + 2 * p - k) / s + 1},
          k, s, p, a};
}
constexpr LayerDesc conv_t(Shape3 in, int out_c, int k, int s, int p, Activation a) {
  return {LayerKind::conv_transpose2d, in,
          Shape3{out_c, (in.h - 1) * s - 2 * p + k, (in.w - 1) * s - 2 * p + k}, k, s, p, a};
}
constexpr LayerDesc max_pool(Shape3 in) {
  return {LayerKind::max_pool2, in, Shape3{in.c, in.h / 2, in.w / 2}, 2, 2, 0, Activation::identity};
}
constexpr LayerDesc avg_pool(Shape3 in) {
  return {LayerKind::avg_pool2, in, Shape3{in.c, in.h / 2, in.w / 2}, 2, 2, 0, Activation::identity};
}

// Appends layers whose input is the previous layer's output.
struct NetworkBuilder {
  NetworkDesc net;
  Shape3 cursor;
  constexpr NetworkBuilder(std::string_view name, Shape3 input) : net{name, {}, 0}, cursor(input) {}
  constexpr NetworkBuilder& add(const LayerDesc& l) {
    net.layers[net.count++] = l;
    cursor = l.out;
    return *this;
  }
  constexpr NetworkBuilder& fc(Shape3 out, Activation a) { return add(nets::fc(cursor, out, a)); }
  constexpr NetworkBuilder& conv(int c, int k, int s, int p, Activation a) {
    return add(nets::conv(cursor, c, k, s, p, a));
  }
  constexpr NetworkBuilder& conv_t(int c, int k, int s, int p, Activation a) {
    return add(nets::conv_t(cursor, c, k, s, p, a));
  }
  constexpr NetworkBuilder& max_pool() { return add(nets::max_pool(cursor)); }
  constexpr NetworkBuilder& avg_pool() { return add(nets::avg_pool(cursor)); }
};

// ---- consistency checks (used in static_asserts below and by the trainer/codegen at run time) ----

constexpr bool layer_is_consistent(const LayerDesc& l) {
  if (l.in.c <= 0 || l.in.h <= 0 || l.in.w <= 0 || l.out.c <= 0 || l.out.h <= 0 || l.out.w <= 0)
    return false;
  switch (l.kind) {
    case LayerKind::fully_connected: return true;
    case LayerKind::conv2d:
      return l.kernel > 0 && l.stride > 0 && l.padding >= 0 &&
             l.out.h == (l.in.h + 2 * l.padding - l.kernel) / l.stride + 1 &&
             l.out.w == (l.in.w + 2 * l.padding - l.kernel) / l.stride + 1;
    case LayerKind::conv_transpose2d:
      return l.kernel > 0 && l.stride > 0 && l.padding >= 0 &&
             l.out.h == (l.in.h - 1) * l.stride - 2 * l.padding + l.kernel &&
             l.out.w == (l.in.w - 1) * l.stride - 2 * l.padding + l.kernel;
    case LayerKind::max_pool2:
    case LayerKind::avg_pool2:
      return l.out.c == l.in.c && l.out.h == l.in.h / 2 && l.out.w == l.in.w / 2;
  }
  return false;
}

constexpr bool network_is_consistent(const NetworkDesc& n) {
  if (n.count == 0 || n.count > max_layers_per_network) return false;
  for (std::size_t i = 0; i < n.count; ++i) {
    if (!layer_is_consistent(n.layers[i])) return false;
    if (i > 0 && n.layers[i].in.size() != n.layers[i - 1].out.size()) return false;
    if (i > 0 && n.layers[i].kind != LayerKind::fully_connected && !(n.layers[i].in == n.layers[i - 1].out))
      return false;
  }
  return true;
}

constexpr bool architecture_is_consistent(const Architecture& a) {
  const std::size_t image = a.image_size();
  return network_is_consistent(a.visual_encoder) && network_is_consistent(a.proprio_encoder) &&
         network_is_consistent(a.visual_decoder) && network_is_consistent(a.proprio_decoder) &&
         a.visual_encoder.input() == Shape3{1, a.image_height, a.image_width} &&
         a.visual_encoder.output().size() == 2 * a.latent_size() &&
         a.proprio_encoder.input().size() == a.proprio_input_size() &&
         a.proprio_encoder.output().size() == a.proprio_output_size() &&
         a.visual_decoder.input().size() == a.latent_size() &&
         a.visual_decoder.output() == Shape3{1, a.image_height, a.image_width} &&
         a.proprio_decoder.input().size() == a.latent_size() &&
         a.proprio_decoder.output().size() == joint_count && image > 0;
}

// ---- the two named configurations ----

// The paper's joint decoder (FC 128 -> 64 -> 7, linear output on normalised joints): both named
// architectures use it, so that they differ only in their visual pathway.
constexpr NetworkDesc paper_joint_decoder(Shape3 latent) {
  return NetworkBuilder("dec_q", latent)
      .fc({128, 1, 1}, Activation::relu)
      .fc({64, 1, 1}, Activation::relu)
      .fc({joint_count, 1, 1}, Activation::identity)
      .net;
}

// mvae128's visual encoder at a given width: four 4x4 stride-2 convolutions (128x128 -> 8x8) with
// `channels` channels, then one fully connected layer to mu_v and logvar_v (2 x latent values).
constexpr NetworkDesc strided_visual_encoder(Shape3 latent, std::array<int, 4> channels) {
  constexpr Activation R = Activation::relu;
  NetworkBuilder b("enc_v", {1, 128, 128});
  for (const int c : channels) b.conv(c, 4, 2, 1, R);  // halves the resolution: 64, 32, 16, 8
  return b.fc({2 * latent.c, latent.h, latent.w}, Activation::identity).net;
}

// Ours, sized for the 1 kHz MAIF step: the visual decoder starts from a fully connected layer to an
// 8x8x32 map (global context for an arm that can be anywhere in the image), then four stride-2
// transposed convolutions that halve the channels as the resolution doubles (32 -> 32 -> 16 -> 8 -> 1),
// so most multiply-adds sit at 32x32 and 64x64 with at most 16 channels. Output identity: the target
// is the [0,1] intensity, a linear last layer keeps the input-VJP from vanishing (no saturation) and
// the loss penalises out-of-range predictions anyway. The visual encoder mirrors it with stride-2
// convolutions; the proprioceptive networks are small MLPs.
constexpr Architecture mvae128() {
  constexpr Activation R = Activation::relu, I = Activation::identity;
  const Shape3 latent{1, 16, 16};
  Architecture a{"mvae128", 128, 128, latent, {}, {}, {}, {}};
  a.visual_encoder = strided_visual_encoder(latent, {8, 16, 32, 32});
  a.proprio_encoder = NetworkBuilder("enc_q", {joint_count, 1, 1})
                          .fc({128, 1, 1}, R)
                          .fc({256, 1, 1}, R)
                          .fc(latent, I)
                          .net;
  a.visual_decoder = NetworkBuilder("dec_v", latent)
                         .fc({32, 8, 8}, R)
                         .conv_t(32, 4, 2, 1, R)  // 32x16x16
                         .conv_t(16, 4, 2, 1, R)  // 16x32x32
                         .conv_t(8, 4, 2, 1, R)   // 8x64x64
                         .conv_t(1, 4, 2, 1, I)   // 1x128x128
                         .net;
  a.proprio_decoder = paper_joint_decoder(latent);
  return a;
}

// mvae128 with the precision fusion and a 1.5x wider visual encoder (12 -> 24 -> 48 -> 48 channels): the
// decoders, and so the controller's step, are mvae128's; the encoders run only at start-up. The joint
// encoder takes the sensor noise std as an 8th input and gives mu_q and logvar_q.
constexpr Architecture mvae128p() {
  constexpr Activation R = Activation::relu, I = Activation::identity;
  Architecture a = mvae128();
  a.name = "mvae128p";
  a.fusion = Fusion::precision;
  a.visual_encoder = strided_visual_encoder(a.latent, {12, 24, 48, 48});
  a.proprio_encoder = NetworkBuilder("enc_q", {joint_count + 1, 1, 1})
                          .fc({128, 1, 1}, R)
                          .fc({256, 1, 1}, R)
                          .fc({2, 16, 16}, I)  // mu_q, logvar_q
                          .net;
  return a;
}

// A precision-fusion architecture turned noise-aware (Fusion::precision_noise): its joint encoder's
// last layer gets a third block of latent_size outputs, [mu_q; logvar_q; logscale_q].
constexpr Architecture noise_aware(Architecture a, std::string_view name) {
  a.name = name;
  a.fusion = Fusion::precision_noise;
  a.proprio_encoder.layers[a.proprio_encoder.count - 1].out.c = 3 * a.latent.c;
  return a;
}

// mvae128p with the noise-aware precision fusion.
constexpr Architecture mvae128pn() { return noise_aware(mvae128p(), "mvae128pn"); }

// The paper's architecture (its Table and its code, see shared/reference/maif-code-facts.md), with
// two deliberate differences: the joint decoder's last layer is linear because joints are normalised
// (the paper's ReLU output needed shifted joints), and the two parallel 2x2 output heads of the
// visual encoder (mu and logvar) are one 2-channel convolution, which computes the same thing.
constexpr Architecture paper() {
  constexpr Activation R = Activation::relu;
  const Shape3 latent{1, 16, 16};
  Architecture a{"paper", 128, 128, latent, {}, {}, {}, {}};
  a.visual_encoder = NetworkBuilder("enc_v", {1, 128, 128})
                         .conv(128, 3, 1, 1, R).max_pool()  // 128x64x64
                         .conv(64, 3, 1, 1, R).avg_pool()   // 64x32x32
                         .conv(32, 3, 1, 1, R).max_pool()   // 32x16x16
                         .conv_t(32, 4, 2, 1, R)            // 32x32x32
                         .conv(16, 2, 1, 1, R).max_pool()   // 16x33x33 -> 16x16x16
                         .conv_t(16, 4, 2, 1, R)            // 16x32x32
                         .conv(2, 2, 1, 1, R).max_pool()    // 2x33x33 -> 2x16x16: mu_v, logvar_v
                         .net;
  a.proprio_encoder = NetworkBuilder("enc_q", {joint_count, 1, 1})
                          .fc({64, 1, 1}, R)
                          .fc({512, 1, 1}, R)
                          .fc({16, 16, 16}, R)
                          .conv(1, 1, 1, 0, R)  // 1x16x16
                          .net;
  a.visual_decoder = NetworkBuilder("dec_v", latent)
                         .conv_t(16, 1, 1, 0, R)  // 16x16x16
                         .conv_t(32, 4, 2, 1, R)  // 32x32x32
                         .conv_t(16, 4, 2, 1, R)  // 16x64x64
                         .conv_t(1, 4, 2, 1, Activation::tanh_relu)
                         .net;
  a.proprio_decoder = paper_joint_decoder(latent);
  return a;
}

// A small test fixture with mvae128's structure at 32x32 (latent 1x8x8), not a controller: the golden
// traces (data/golden/) and the Cortex-M7 image under QEMU run it, because a whole trace of it replays
// in well under a second even emulated. ReLU and identity only (no libm-dependent activation), so
// its outputs are the same bits wherever IEEE float arithmetic is.
constexpr Architecture fixture32() {
  constexpr Activation R = Activation::relu, I = Activation::identity;
  const Shape3 latent{1, 8, 8};
  Architecture a{"fixture32", 32, 32, latent, {}, {}, {}, {}};
  a.visual_encoder = NetworkBuilder("enc_v", {1, 32, 32})
                         .conv(4, 4, 2, 1, R)  // 4x16x16
                         .conv(8, 4, 2, 1, R)  // 8x8x8
                         .conv(2, 3, 1, 1, I)  // 2x8x8: mu_v, logvar_v
                         .net;
  a.proprio_encoder = NetworkBuilder("enc_q", {joint_count, 1, 1}).fc({32, 1, 1}, R).fc(latent, I).net;
  a.visual_decoder = NetworkBuilder("dec_v", latent)
                         .fc({8, 8, 8}, R)
                         .conv_t(4, 4, 2, 1, R)  // 4x16x16
                         .conv_t(1, 4, 2, 1, I)  // 1x32x32
                         .net;
  a.proprio_decoder = NetworkBuilder("dec_q", latent)
                          .fc({32, 1, 1}, R)
                          .fc({joint_count, 1, 1}, I)
                          .net;
  return a;
}

// fixture32 with the precision fusion: what the kernel's start-up encoder is tested on (tests/maif).
constexpr Architecture fixture32p() {
  constexpr Activation R = Activation::relu, I = Activation::identity;
  Architecture a = fixture32();
  a.name = "fixture32p";
  a.fusion = Fusion::precision;
  a.proprio_encoder = NetworkBuilder("enc_q", {joint_count + 1, 1, 1}).fc({32, 1, 1}, R).fc({2, 8, 8}, I).net;
  return a;
}

// A precision-fusion architecture with the sensor-only fusion (Fusion::precision_sensor): the same
// shapes, the joint encoder's second output block read as logscale_q.
constexpr Architecture sensor_only(Architecture a, std::string_view name) {
  a.name = name;
  a.fusion = Fusion::precision_sensor;
  return a;
}

constexpr Architecture mvae128ps() { return sensor_only(mvae128p(), "mvae128ps"); }
constexpr Architecture fixture32ps() { return sensor_only(fixture32p(), "fixture32ps"); }  // tests/maif

// fixture32p with the noise-aware precision fusion (tests/maif: the start-up encoder's third output block).
constexpr Architecture fixture32pn() { return noise_aware(fixture32p(), "fixture32pn"); }

inline constexpr std::array<std::string_view, 9> architecture_names{
    "mvae128", "mvae128p", "mvae128pn", "mvae128ps", "paper", "fixture32", "fixture32p", "fixture32pn", "fixture32ps"};

// Looks an architecture up by its name; false if there is none of that name.
constexpr bool find_architecture(std::string_view name, Architecture& out) {
  if (name == "mvae128") { out = mvae128(); return true; }
  if (name == "mvae128p") { out = mvae128p(); return true; }
  if (name == "mvae128pn") { out = mvae128pn(); return true; }
  if (name == "mvae128ps") { out = mvae128ps(); return true; }
  if (name == "paper") { out = paper(); return true; }
  if (name == "fixture32") { out = fixture32(); return true; }
  if (name == "fixture32p") { out = fixture32p(); return true; }
  if (name == "fixture32pn") { out = fixture32pn(); return true; }
  if (name == "fixture32ps") { out = fixture32ps(); return true; }
  return false;
}

static_assert(architecture_is_consistent(mvae128()));
static_assert(architecture_is_consistent(mvae128p()));
static_assert(architecture_is_consistent(mvae128pn()));
static_assert(architecture_is_consistent(paper()));
static_assert(architecture_is_consistent(fixture32()));
static_assert(architecture_is_consistent(fixture32p()));
static_assert(architecture_is_consistent(fixture32pn()));
static_assert(architecture_is_consistent(fixture32ps()));
static_assert(architecture_is_consistent(mvae128ps()));
// The controller's speed budget: both decoders forward at or under ~10M multiply-adds.
static_assert(mvae128().decoder_multiply_adds() <= 10'000'000);

}  // namespace maif::nets
