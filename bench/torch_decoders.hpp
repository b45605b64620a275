#pragma once
// The MVAE decoders (visual g_v and proprioceptive g_q) of one architecture in libtorch, built layer
// by layer from maif/nets/architecture.hpp and loaded from the same safetensors file the generated
// model header was made from: the libtorch side of maif-bench's comparison (issue 6).
//
// This header does not include libtorch, so maif_bench.cpp (built with maif_kernel_fast's
// -march=native) never compiles a torch header; torch_decoders.cpp is built with the project's
// default flags in its own library. Errors are std::runtime_error with a one-line message.
#include <cstddef>
#include <memory>
#include <string>

#include "maif/nets/architecture.hpp"

namespace maif::bench {

// One intra-op and one inter-op thread for libtorch. libtorch accepts the inter-op count only before
// its first parallel work, so call this before anything else touches libtorch; later calls do nothing.
void use_one_torch_thread();
int torch_intra_op_threads();
std::string torch_version();  // libtorch's TORCH_VERSION, e.g. "1.13.0"
// The BLAS libtorch's GEMMs run on, found at run time (which library the process's sgemm_ resolved to;
// OpenBLAS also names its build and thread count), e.g. "OpenBLAS (...), 1 thread(s), sgemm_ from /usr/...".
std::string torch_blas();

class TorchDecoders {
 public:
  // Reads `weights_path` (a maif model file, see maif/nets/model_io.hpp): its "architecture" metadata
  // must name `arch`, its SHA-256 must equal `expected_sha256` unless that is empty, and every
  // "dec_v.<i>.weight|bias" / "dec_q.<i>.weight|bias" tensor must have the shape the layer list gives.
  TorchDecoders(const nets::Architecture& arch, const std::string& weights_path,
                const std::string& expected_sha256 = {});
  ~TorchDecoders();
  TorchDecoders(const TorchDecoders&) = delete;
  TorchDecoders& operator=(const TorchDecoders&) = delete;

  std::size_t latent_size() const;
  std::size_t image_size() const;   // g_v's output: [0,1] intensities, row-major H x W
  std::size_t joint_count() const;  // g_q's output: normalised joints

  // image = g_v(z), joints = g_q(z), without autograd.
  void forward(const float* z, float* image, float* joints) const;

  // What one MAIF step asks of the decoders: both forwards at z with autograd recording, then
  // dz = d/dz (<image_cotangent, g_v(z)> + <joint_cotangent, g_q(z)>) by one autograd pass (the
  // weights do not require gradients). Batch 1; the inputs are copied into fresh tensors on each call.
  void forward_and_input_gradient(const float* z, const float* image_cotangent, const float* joint_cotangent,
                                  float* dz) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace maif::bench
