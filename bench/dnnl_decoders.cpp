// oneDNN decoders from the architecture description (see dnnl_decoders.hpp). Written against the
// oneDNN 2.x C++ API (operation descriptors), which is what Debian 12 ships (2.6.3).
#include "dnnl_decoders.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <oneapi/dnnl/dnnl.hpp>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include "decoder_file.hpp"

namespace maif::bench {

namespace {

using nets::Activation;
using nets::LayerDesc;
using nets::LayerKind;
using nets::NetworkDesc;
using dnnl::algorithm;
using dnnl::memory;
using dnnl::prop_kind;
using Tag = memory::format_tag;
using Dims = memory::dims;

struct Op {
  dnnl::primitive primitive;
  std::unordered_map<int, memory> args;
};

memory::desc plain_desc(const Dims& dims) {
  return memory::desc(dims, memory::data_type::f32, dims.size() == 2 ? Tag::nc : Tag::nchw);
}

Dims dims_of(const nets::Shape3& s, bool flat) {
  if (flat) return {1, static_cast<memory::dim>(s.size())};
  return {1, s.c, s.h, s.w};
}

// A tensor with one channel stays plain: a blocked layout would pad it to 16 channels.
memory::desc activation_desc(const Dims& dims) {
  if (dims.size() == 2 || dims[1] == 1) return plain_desc(dims);
  return memory::desc(dims, memory::data_type::f32, Tag::any);
}

// The eltwise algorithms, forward (post-op) and backward from the stored output (use_dst_for_bwd),
// that make up an activation; tanh_relu = tanh(relu(x)), whose VJP through y is relu's mask times
// tanh's 1 - y^2 (y > 0 exactly where relu(x) > 0).
struct EltwiseSteps {
  std::vector<algorithm> forward, backward;
};
EltwiseSteps eltwise_steps(Activation a) {
  switch (a) {
    case Activation::identity: return {};
    case Activation::relu: return {{algorithm::eltwise_relu}, {algorithm::eltwise_relu_use_dst_for_bwd}};
    case Activation::sigmoid: return {{algorithm::eltwise_logistic}, {algorithm::eltwise_logistic_use_dst_for_bwd}};
    case Activation::tanh_relu:
      return {{algorithm::eltwise_relu, algorithm::eltwise_tanh},
              {algorithm::eltwise_tanh_use_dst_for_bwd, algorithm::eltwise_relu_use_dst_for_bwd}};
  }
  throw std::runtime_error("dnnl decoders: unknown activation");
}

dnnl::primitive_attr activation_attr(Activation a) {
  dnnl::post_ops po;
  for (algorithm alg : eltwise_steps(a).forward) po.append_eltwise(1.0f, alg, 0.0f, 0.0f);
  dnnl::primitive_attr attr;
  attr.set_post_ops(po);
  return attr;
}

struct Network {
  std::vector<Op> forward_ops, backward_ops;
  memory input, output, output_cotangent, input_gradient;  // plain; the caller's side
  std::vector<std::string> tuning;
  int activation_reorders = 0;
};

class NetworkBuilder {
 public:
  NetworkBuilder(const dnnl::engine& engine, dnnl::stream& stream) : engine_(engine), stream_(stream) {}

  Network build(const NetworkDesc& net, const nets::SafetensorsFile& file, const std::string& what) {
    Network n;
    const LayerDesc& first = net[0];
    n.input = memory(plain_desc(dims_of(first.in, first.kind == LayerKind::fully_connected)), engine_);
    std::vector<Layer> layers;
    memory x = n.input;
    for (std::size_t i = 0; i < net.count; ++i) {
      const LayerDesc& d = net[i];
      const std::string prefix = std::string(net.name) + "." + std::to_string(i);
      const std::vector<float>& w = decoder_tensor(file, prefix + ".weight", d, false, what);
      const std::vector<float>& b = decoder_tensor(file, prefix + ".bias", d, true, what);
      if (d.kind == LayerKind::fully_connected) layers.push_back(forward_fc(n, d, x, w, b));
      else if (d.kind == LayerKind::conv_transpose2d) layers.push_back(forward_conv_t(n, d, x, w, b));
      else throw std::runtime_error(what + ": oneDNN decoders support fully connected and transposed convolution layers");
      x = layers.back().y;
    }
    n.output = to_desc(n.forward_ops, x, plain_desc(x.get_desc().dims()), n.activation_reorders);
    n.output_cotangent = memory(n.output.get_desc(), engine_);
    memory dy = n.output_cotangent;
    for (std::size_t i = layers.size(); i-- > 0;) dy = backward(n, layers[i], dy);
    n.input_gradient = to_desc(n.backward_ops, dy, plain_desc({1, static_cast<memory::dim>(first.in.size())}),
                               n.activation_reorders);
    return n;
  }

 private:
  struct Layer {
    LayerDesc desc;
    memory y;  // the forward output (after the activation), read by the eltwise backward
    // Exactly one of these is set: the forward primitive descriptor, the hint of the backward one.
    dnnl::inner_product_forward::primitive_desc fc;
    dnnl::deconvolution_forward::primitive_desc conv_t;
    memory user_weights;  // the file's layout, reordered once for each primitive that reads it
  };

  // x as a memory of descriptor `target`: itself if it has it, a reinterpretation of the buffer where
  // both are plain (the flat vector and the CHW map of the same values), else through a reorder
  // primitive appended to `ops` (an activation reorder: it runs in every call).
  memory to_desc(std::vector<Op>& ops, const memory& x, const memory::desc& target, int& reorders) {
    const memory::desc xd = x.get_desc();
    if (xd == target) return x;
    const Dims xdims = xd.dims(), tdims = target.dims();
    if (xdims == tdims) {
      memory y(target, engine_);
      ops.push_back({dnnl::reorder(x, y), {{DNNL_ARG_FROM, x}, {DNNL_ARG_TO, y}}});
      ++reorders;
      return y;
    }
    const memory plain = to_desc(ops, x, plain_desc(xdims), reorders);
    const memory reshaped(plain_desc(tdims), engine_, plain.get_data_handle());
    return to_desc(ops, reshaped, target, reorders);
  }

  memory reordered_weights(const memory& user, const memory::desc& wanted) {
    if (user.get_desc() == wanted) return user;
    memory w(wanted, engine_);
    memory from = user;
    dnnl::reorder(from, w).execute(stream_, from, w);
    stream_.wait();
    return w;
  }

  memory user_memory(const Dims& dims, Tag tag, const std::vector<float>& values) {
    memory m({dims, memory::data_type::f32, tag}, engine_);
    std::memcpy(m.get_data_handle(), values.data(), values.size() * sizeof(float));
    return m;
  }

  Layer forward_fc(Network& n, const LayerDesc& d, const memory& x, const std::vector<float>& w,
                   const std::vector<float>& b) {
    const auto in = static_cast<memory::dim>(d.in.size()), out = static_cast<memory::dim>(d.out.size());
    const memory::desc src = plain_desc({1, in}), dst = plain_desc({1, out});
    const memory::desc weights({out, in}, memory::data_type::f32, Tag::any);
    const memory::desc bias({out}, memory::data_type::f32, Tag::x);
    const dnnl::inner_product_forward::desc fd(prop_kind::forward_training, src, weights, bias, dst);
    Layer L{d, {}, dnnl::inner_product_forward::primitive_desc(fd, activation_attr(d.activation), engine_), {},
            user_memory({out, in}, Tag::oi, w)};
    const memory xs = to_desc(n.forward_ops, x, L.fc.src_desc(), n.activation_reorders);
    L.y = memory(L.fc.dst_desc(), engine_);
    n.forward_ops.push_back({dnnl::inner_product_forward(L.fc),
                             {{DNNL_ARG_SRC, xs},
                              {DNNL_ARG_WEIGHTS, reordered_weights(L.user_weights, L.fc.weights_desc())},
                              {DNNL_ARG_BIAS, user_memory({out}, Tag::x, b)},
                              {DNNL_ARG_DST, L.y}}});
    return L;
  }

  static dnnl::deconvolution_forward::desc conv_t_desc(const LayerDesc& d, bool with_bias) {
    const Dims src = dims_of(d.in, false), dst = dims_of(d.out, false);
    const memory::desc weights({d.out.c, d.in.c, d.kernel, d.kernel}, memory::data_type::f32, Tag::any);
    const Dims strides{d.stride, d.stride}, padding{d.padding, d.padding};
    if (with_bias)
      return {prop_kind::forward_training, algorithm::deconvolution_direct, activation_desc(src), weights,
              memory::desc({d.out.c}, memory::data_type::f32, Tag::x), activation_desc(dst), strides, padding, padding};
    return {prop_kind::forward_training, algorithm::deconvolution_direct, activation_desc(src), weights,
            activation_desc(dst), strides, padding, padding};
  }

  // Median time of `ops` over a few runs (their inputs hold whatever the buffers hold: the cost does
  // not depend on the values, and every buffer was filled with a finite constant).
  double median_us(const std::vector<Op>& ops) {
    std::vector<double> us;
    for (int r = 0; r < 41; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (const Op& op : ops) op.primitive.execute(stream_, op.args);
      stream_.wait();
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::nth_element(us.begin(), us.begin() + 20, us.end());
    return us[20];
  }

  // A descriptor of `dims` in the layout of `like` (which has other dims): the plain and the channel-
  // blocked layouts oneDNN's CPU primitives pick for activations.
  static memory::desc same_layout(const Dims& dims, const memory::desc& like) {
    const Dims like_dims = like.dims();
    for (Tag tag : {Tag::nchw, Tag::nhwc, Tag::nChw8c, Tag::nChw16c})
      if (like == memory::desc(like_dims, memory::data_type::f32, tag)) return {dims, memory::data_type::f32, tag};
    return {dims, memory::data_type::f32, Tag::nchw};
  }

  static void fill(const memory& m, float value) {
    float* p = static_cast<float*>(m.get_data_handle());
    std::fill(p, p + m.get_desc().get_size() / sizeof(float), value);
  }

  Layer forward_conv_t(Network& n, const LayerDesc& d, const memory& x, const std::vector<float>& w,
                       const std::vector<float>& b) {
    const memory user_weights = user_memory({d.out.c, d.in.c, d.kernel, d.kernel}, Tag::iohw, w);
    // Candidate 1: the bias inside the deconvolution, the activation as its post-op.
    const dnnl::deconvolution_forward::primitive_desc fused(conv_t_desc(d, true), activation_attr(d.activation),
                                                            engine_);
    // Candidate 2: the deconvolution without bias, then a binary add of the bias broadcast over the
    // plane, with the activation as the binary's post-op. Not in place: oneDNN 2.6.3's jit binary gave
    // wrong results in place on a channel-padded blocked layout (8 channels in 16-blocks, mvae128's
    // 8x64x64), caught by maif-bench's check against the kernel.
    const dnnl::deconvolution_forward::primitive_desc bare(conv_t_desc(d, false), engine_);
    // The bias as a 1 x C x 1 x 1 tensor in the destination's own layout: with plain nchw next to a
    // blocked destination oneDNN 2.6 falls back to its reference binary (~30x slower here).
    const memory bias_plane = reordered_weights(user_memory({1, d.out.c, 1, 1}, Tag::nchw, b),
                                                same_layout({1, d.out.c, 1, 1}, bare.dst_desc()));
    const dnnl::binary::primitive_desc add(
        dnnl::binary::desc(algorithm::binary_add, bare.dst_desc(), bias_plane.get_desc(), bare.dst_desc()),
        activation_attr(d.activation), engine_);

    std::vector<Op> fused_ops, binary_ops;
    int unused = 0;
    const memory xf = to_desc(fused_ops, x, fused.src_desc(), unused);
    const memory yf(fused.dst_desc(), engine_);
    fused_ops.push_back({dnnl::deconvolution_forward(fused),
                         {{DNNL_ARG_SRC, xf},
                          {DNNL_ARG_WEIGHTS, reordered_weights(user_weights, fused.weights_desc())},
                          {DNNL_ARG_BIAS, user_memory({d.out.c}, Tag::x, b)},
                          {DNNL_ARG_DST, yf}}});
    const memory xb = to_desc(binary_ops, x, bare.src_desc(), unused);
    const memory yb(bare.dst_desc(), engine_);
    binary_ops.push_back({dnnl::deconvolution_forward(bare),
                          {{DNNL_ARG_SRC, xb},
                           {DNNL_ARG_WEIGHTS, reordered_weights(user_weights, bare.weights_desc())},
                           {DNNL_ARG_DST, yb}}});
    const memory ybias(bare.dst_desc(), engine_);
    binary_ops.push_back({dnnl::binary(add), {{DNNL_ARG_SRC_0, yb}, {DNNL_ARG_SRC_1, bias_plane}, {DNNL_ARG_DST, ybias}}});
    for (const memory& m : {x, xf, xb}) fill(m, 0.1f);
    const bool use_binary = median_us(binary_ops) < median_us(fused_ops);

    // Keep the chosen candidate; its reorder of x (if any) is counted as an activation reorder.
    std::vector<Op>& chosen = use_binary ? binary_ops : fused_ops;
    if (chosen.size() > (use_binary ? 2u : 1u)) ++n.activation_reorders;
    for (Op& op : chosen) n.forward_ops.push_back(std::move(op));
    n.tuning.push_back(std::string(use_binary ? "binary" : "fused") + " bias");
    Layer L{d, use_binary ? ybias : yf, {}, use_binary ? bare : fused, user_weights};
    return L;
  }

  // The VJP of one layer: activation (eltwise backward, in place, from the stored output), then the
  // layer's backward_data. Returns the input cotangent.
  memory backward(Network& n, const Layer& L, const memory& dy_in) {
    const memory::desc yd = L.y.get_desc();
    memory dy = to_desc(n.backward_ops, dy_in, yd, n.activation_reorders);
    for (algorithm alg : eltwise_steps(L.desc.activation).backward) {
      const dnnl::eltwise_forward::primitive_desc hint(
          {prop_kind::forward_training, alg, yd, 0.0f, 0.0f}, engine_);
      const dnnl::eltwise_backward::primitive_desc pd({alg, yd, yd, 0.0f, 0.0f}, engine_, hint);
      n.backward_ops.push_back(
          {dnnl::eltwise_backward(pd), {{DNNL_ARG_DIFF_DST, dy}, {DNNL_ARG_DST, L.y}, {DNNL_ARG_DIFF_SRC, dy}}});
    }
    const LayerDesc& d = L.desc;
    if (d.kind == LayerKind::fully_connected) {
      const auto in = static_cast<memory::dim>(d.in.size()), out = static_cast<memory::dim>(d.out.size());
      const dnnl::inner_product_backward_data::primitive_desc pd(
          {plain_desc({1, in}), memory::desc({out, in}, memory::data_type::f32, Tag::any), plain_desc({1, out})},
          engine_, L.fc);
      const memory ddst = to_desc(n.backward_ops, dy, pd.diff_dst_desc(), n.activation_reorders);
      const memory dx(pd.diff_src_desc(), engine_);
      n.backward_ops.push_back({dnnl::inner_product_backward_data(pd),
                                {{DNNL_ARG_DIFF_DST, ddst},
                                 {DNNL_ARG_WEIGHTS, reordered_weights(L.user_weights, pd.weights_desc())},
                                 {DNNL_ARG_DIFF_SRC, dx}}});
      return dx;
    }
    const Dims strides{d.stride, d.stride}, padding{d.padding, d.padding};
    const dnnl::deconvolution_backward_data::primitive_desc pd(
        {algorithm::deconvolution_direct, activation_desc(dims_of(d.in, false)),
         memory::desc({d.out.c, d.in.c, d.kernel, d.kernel}, memory::data_type::f32, Tag::any),
         activation_desc(dims_of(d.out, false)), strides, padding, padding},
        engine_, L.conv_t);
    const memory ddst = to_desc(n.backward_ops, dy, pd.diff_dst_desc(), n.activation_reorders);
    const memory dx(pd.diff_src_desc(), engine_);
    n.backward_ops.push_back({dnnl::deconvolution_backward_data(pd),
                              {{DNNL_ARG_DIFF_DST, ddst},
                               {DNNL_ARG_WEIGHTS, reordered_weights(L.user_weights, pd.weights_desc())},
                               {DNNL_ARG_DIFF_SRC, dx}}});
    return dx;
  }

  dnnl::engine engine_;
  dnnl::stream& stream_;
};

void run(const std::vector<Op>& ops, dnnl::stream& stream) {
  for (const Op& op : ops) op.primitive.execute(stream, op.args);
}

void copy_in(const memory& m, const float* values, std::size_t n) {
  std::memcpy(m.get_data_handle(), values, n * sizeof(float));
}
void copy_out(const memory& m, float* values, std::size_t n) {
  std::memcpy(values, m.get_data_handle(), n * sizeof(float));
}

const char* isa_name(dnnl::cpu_isa isa) {
  switch (isa) {
    case dnnl::cpu_isa::sse41: return "sse41";
    case dnnl::cpu_isa::avx: return "avx";
    case dnnl::cpu_isa::avx2: return "avx2";
    case dnnl::cpu_isa::avx512_core: return "avx512_core";
    case dnnl::cpu_isa::avx512_core_vnni: return "avx512_core_vnni";
    case dnnl::cpu_isa::avx512_core_bf16: return "avx512_core_bf16";
    case dnnl::cpu_isa::avx512_core_amx: return "avx512_core_amx";
    case dnnl::cpu_isa::avx2_vnni: return "avx2_vnni";
    default: return "other";
  }
}

}  // namespace

std::string dnnl_version() {
  const dnnl::version_t* v = dnnl::version();
  return std::to_string(v->major) + "." + std::to_string(v->minor) + "." + std::to_string(v->patch) +
         " (CPU runtime " + (v->cpu_runtime == DNNL_RUNTIME_OMP ? "OpenMP" : "other") + ", ISA " + isa_name(dnnl::get_effective_cpu_isa()) + ")";
}

struct DnnlDecoders::Impl {
  nets::Architecture arch;
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  mutable dnnl::stream stream{engine};
  Network visual, proprio;
};

DnnlDecoders::DnnlDecoders(const nets::Architecture& arch, const std::string& weights_path,
                           const std::string& expected_sha256)
    : impl_(std::make_unique<Impl>()) {
  omp_set_num_threads(1);
  const std::string what = "dnnl decoders: " + weights_path;
  const nets::SafetensorsFile file = open_decoder_file(arch, weights_path, expected_sha256, what);
  impl_->arch = arch;
  NetworkBuilder builder(impl_->engine, impl_->stream);
  impl_->visual = builder.build(arch.visual_decoder, file, what);
  impl_->proprio = builder.build(arch.proprio_decoder, file, what);
}

DnnlDecoders::~DnnlDecoders() = default;

std::size_t DnnlDecoders::latent_size() const { return impl_->arch.latent_size(); }
std::size_t DnnlDecoders::image_size() const { return impl_->arch.visual_decoder.output().size(); }
std::size_t DnnlDecoders::joint_count() const { return impl_->arch.proprio_decoder.output().size(); }

void DnnlDecoders::forward(const float* z, float* image, float* joints) const {
  copy_in(impl_->visual.input, z, latent_size());
  copy_in(impl_->proprio.input, z, latent_size());
  run(impl_->visual.forward_ops, impl_->stream);
  run(impl_->proprio.forward_ops, impl_->stream);
  impl_->stream.wait();
  copy_out(impl_->visual.output, image, image_size());
  copy_out(impl_->proprio.output, joints, joint_count());
}

void DnnlDecoders::forward_and_input_gradient(const float* z, const float* image_cotangent,
                                              const float* joint_cotangent, float* dz) const {
  Impl& m = *impl_;
  copy_in(m.visual.input, z, latent_size());
  copy_in(m.proprio.input, z, latent_size());
  run(m.visual.forward_ops, m.stream);
  run(m.proprio.forward_ops, m.stream);
  copy_in(m.visual.output_cotangent, image_cotangent, image_size());
  copy_in(m.proprio.output_cotangent, joint_cotangent, joint_count());
  run(m.visual.backward_ops, m.stream);
  run(m.proprio.backward_ops, m.stream);
  m.stream.wait();
  const float* dv = static_cast<const float*>(m.visual.input_gradient.get_data_handle());
  const float* dq = static_cast<const float*>(m.proprio.input_gradient.get_data_handle());
  for (std::size_t i = 0; i < latent_size(); ++i) dz[i] = dv[i] + dq[i];
}

std::string DnnlDecoders::tuning() const {
  std::string s = "dec_v transposed convolutions:";
  for (const std::string& t : impl_->visual.tuning) s += " " + t + ";";
  s += " activation reorders per call: " +
       std::to_string(impl_->visual.activation_reorders + impl_->proprio.activation_reorders);
  return s;
}

}  // namespace maif::bench
