// libtorch decoders from the architecture description (see torch_decoders.hpp). Built with the
// project's default flags, apart from maif_bench.cpp: the only translation unit that sees torch headers.
#include "torch_decoders.hpp"

#include <dlfcn.h>
#include <torch/torch.h>
#include <torch/version.h>

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include "decoder_file.hpp"
#include "maif/nets/safetensors.hpp"

namespace maif::bench {

namespace {

using nets::Activation;
using nets::LayerDesc;
using nets::LayerKind;
using nets::NetworkDesc;

struct TorchLayer {
  LayerDesc desc;
  torch::nn::AnyModule module;
};

torch::nn::AnyModule make_module(const LayerDesc& d) {
  namespace nn = torch::nn;
  const auto in_size = static_cast<std::int64_t>(d.in.size()), out_size = static_cast<std::int64_t>(d.out.size());
  switch (d.kind) {
    case LayerKind::fully_connected: return nn::AnyModule(nn::Linear(nn::LinearOptions(in_size, out_size)));
    case LayerKind::conv2d:
      return nn::AnyModule(
          nn::Conv2d(nn::Conv2dOptions(d.in.c, d.out.c, d.kernel).stride(d.stride).padding(d.padding)));
    case LayerKind::conv_transpose2d:
      return nn::AnyModule(nn::ConvTranspose2d(
          nn::ConvTranspose2dOptions(d.in.c, d.out.c, d.kernel).stride(d.stride).padding(d.padding)));
    case LayerKind::max_pool2: return nn::AnyModule(nn::MaxPool2d(nn::MaxPool2dOptions(d.kernel).stride(d.stride)));
    case LayerKind::avg_pool2: return nn::AnyModule(nn::AvgPool2d(nn::AvgPool2dOptions(d.kernel).stride(d.stride)));
  }
  throw std::runtime_error("torch decoders: unknown layer kind");
}

torch::Tensor activate(const torch::Tensor& x, Activation a) {
  switch (a) {
    case Activation::identity: return x;
    case Activation::relu: return torch::relu(x);
    case Activation::sigmoid: return torch::sigmoid(x);
    case Activation::tanh_relu: return torch::tanh(torch::relu(x));
  }
  throw std::runtime_error("torch decoders: unknown activation");
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ',';
    s += std::to_string(shape[i]);
  }
  s += ']';
  return s;
}

// Copies the file's tensor `name` into `parameter` after checking that the file, the architecture and
// the torch module agree on its shape (the module's layout is PyTorch's, which is the file's).
void load_parameter(torch::Tensor& parameter, nets::SafetensorsFile& file, const std::string& name,
                    const std::vector<std::int64_t>& expected_shape, const std::string& what) {
  const auto it = file.tensors.find(name);
  if (it == file.tensors.end()) throw std::runtime_error(what + ": no tensor " + name);
  nets::Tensor& t = it->second;
  if (t.shape != expected_shape)
    throw std::runtime_error(what + ": " + name + " has shape " + shape_text(t.shape) + ", the architecture gives " +
                             shape_text(expected_shape));
  if (parameter.sizes().vec() != expected_shape)
    throw std::runtime_error(what + ": the torch module's " + name + " has shape " +
                             shape_text(parameter.sizes().vec()) + ", the architecture gives " +
                             shape_text(expected_shape));
  const torch::NoGradGuard no_grad;
  parameter.copy_(torch::from_blob(t.values.data(), expected_shape, torch::kFloat32));
}

std::vector<TorchLayer> build_network(const NetworkDesc& net, nets::SafetensorsFile& file, const std::string& what) {
  std::vector<TorchLayer> layers;
  for (std::size_t i = 0; i < net.count; ++i) {
    const LayerDesc& d = net[i];
    TorchLayer layer{d, make_module(d)};
    if (d.has_parameters()) {
      const auto shape4 = d.weight_shape();
      const std::vector<std::int64_t> weight_shape(shape4.begin(), shape4.begin() + d.weight_rank());
      const std::string prefix = std::string(net.name) + "." + std::to_string(i);  // model_io.hpp's names
      for (auto& item : layer.module.ptr()->named_parameters()) {
        const std::string& key = item.key();
        if (key == "weight") load_parameter(item.value(), file, prefix + ".weight", weight_shape, what);
        else if (key == "bias")
          load_parameter(item.value(), file, prefix + ".bias", {static_cast<std::int64_t>(d.bias_count())}, what);
        else throw std::runtime_error(what + ": unexpected torch parameter " + key + " in " + prefix);
      }
    }
    // The controller differentiates with respect to z only; gradients for the weights would be work
    // that the MAIF step does not do.
    for (torch::Tensor& p : layer.module.ptr()->parameters()) p.requires_grad_(false);
    layers.push_back(std::move(layer));
  }
  return layers;
}

torch::Tensor run(std::vector<TorchLayer>& layers, torch::Tensor x) {
  for (TorchLayer& layer : layers) {
    const LayerDesc& d = layer.desc;
    // A fully connected layer reads the flat vector, the others a CHW map: the same values (PyTorch's
    // view), so a layer's (C,H,W) output shape is only a reshape for the next.
    x = d.kind == LayerKind::fully_connected ? x.reshape({1, static_cast<std::int64_t>(d.in.size())})
                                             : x.reshape({1, d.in.c, d.in.h, d.in.w});
    x = activate(layer.module.forward(x), d.activation);
  }
  return x.reshape({1, -1});
}

torch::Tensor row_from(const float* values, std::size_t n) {
  torch::Tensor t = torch::empty({1, static_cast<std::int64_t>(n)}, torch::kFloat32);
  std::memcpy(t.data_ptr<float>(), values, n * sizeof(float));
  return t;
}

void copy_out(const torch::Tensor& t, float* out, std::size_t n) {
  const torch::Tensor c = t.detach().contiguous();
  if (static_cast<std::size_t>(c.numel()) != n) throw std::runtime_error("torch decoders: unexpected output size");
  std::memcpy(out, c.data_ptr<float>(), n * sizeof(float));
}

}  // namespace

namespace {
// OpenBLAS's own entry points, looked up at run time: present only when the BLAS that libtorch's
// libblas.so.3 resolved to is OpenBLAS (Debian's alternatives pick it when libopenblas0-* is installed).
template <class F>
F openblas_function(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_DEFAULT, name));
}
}  // namespace

void use_one_torch_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    torch::set_num_threads(1);
    at::set_num_interop_threads(1);
    // OpenBLAS keeps its own thread pool (OPENBLAS_NUM_THREADS); one thread, as everything else.
    if (const auto set_threads = openblas_function<void (*)(int)>("openblas_set_num_threads")) set_threads(1);
  });
}

std::string torch_blas() {
  // The library the process's sgemm_ (the BLAS symbol libtorch's CPU GEMM calls) comes from.
  std::string file = "?";
  Dl_info info{};
  if (void* sgemm = dlsym(RTLD_DEFAULT, "sgemm_"); sgemm && dladdr(sgemm, &info) && info.dli_fname) {
    char resolved[PATH_MAX];
    file = realpath(info.dli_fname, resolved) ? resolved : info.dli_fname;
  }
  std::string name = "unknown BLAS";
  if (const auto config = openblas_function<char* (*)()>("openblas_get_config")) {
    name = std::string("OpenBLAS (") + config() + ")";
    if (const auto threads = openblas_function<int (*)()>("openblas_get_num_threads"))
      name += ", " + std::to_string(threads()) + " thread(s)";
  } else if (file.find("/blas/") != std::string::npos) {
    name = "reference BLAS (netlib libblas3)";
  }
  return name + ", sgemm_ from " + file;
}

int torch_intra_op_threads() { return torch::get_num_threads(); }

std::string torch_version() { return TORCH_VERSION; }

struct TorchDecoders::Impl {
  nets::Architecture arch;
  std::vector<TorchLayer> visual, proprio;
};

TorchDecoders::TorchDecoders(const nets::Architecture& arch, const std::string& weights_path,
                             const std::string& expected_sha256)
    : impl_(std::make_unique<Impl>()) {
  const std::string what = "torch decoders: " + weights_path;
  nets::SafetensorsFile file = open_decoder_file(arch, weights_path, expected_sha256, what);
  impl_->arch = arch;
  impl_->visual = build_network(arch.visual_decoder, file, what);
  impl_->proprio = build_network(arch.proprio_decoder, file, what);
}

TorchDecoders::~TorchDecoders() = default;

std::size_t TorchDecoders::latent_size() const { return impl_->arch.latent_size(); }
std::size_t TorchDecoders::image_size() const { return impl_->arch.visual_decoder.output().size(); }
std::size_t TorchDecoders::joint_count() const { return impl_->arch.proprio_decoder.output().size(); }

void TorchDecoders::forward(const float* z, float* image, float* joints) const {
  const torch::NoGradGuard no_grad;
  const torch::Tensor latent = row_from(z, latent_size());
  copy_out(run(impl_->visual, latent), image, image_size());
  copy_out(run(impl_->proprio, latent), joints, joint_count());
}

void TorchDecoders::forward_and_input_gradient(const float* z, const float* image_cotangent,
                                               const float* joint_cotangent, float* dz) const {
  const torch::Tensor latent = row_from(z, latent_size()).requires_grad_(true);
  const torch::Tensor image = run(impl_->visual, latent);
  const torch::Tensor joints = run(impl_->proprio, latent);
  // One backward pass through both graphs with the cotangents as grad_outputs: the gradient of
  // <image_cotangent, g_v(z)> + <joint_cotangent, g_q(z)>, without forming the scalar.
  const std::vector<torch::Tensor> gradient = torch::autograd::grad(
      {image, joints}, {latent}, {row_from(image_cotangent, image_size()), row_from(joint_cotangent, joint_count())});
  copy_out(gradient.at(0), dz, latent_size());
}

}  // namespace maif::bench
