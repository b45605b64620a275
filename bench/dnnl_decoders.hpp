#pragma once
// The MVAE decoders (visual g_v and proprioceptive g_q) of one architecture as oneDNN primitives, built
// layer by layer from maif/nets/architecture.hpp and loaded from the same safetensors file the
// generated model header was made from: maif-bench's oneDNN anchor (issue 14).
//
// Tuned the way oneDNN is meant to be used for a fixed batch-1 network: every primitive is created
// once, every weight tensor is reordered once into the layout its primitive asked for (format_tag::any),
// activations are fused as eltwise post-ops in the forward pass and run as eltwise backward primitives
// (the "use_dst_for_bwd" algorithms, from the stored outputs) in the VJP, fully connected layers are
// inner_product forward / backward_data, transposed convolutions deconvolution forward / backward_data.
// Two things oneDNN 2.6 does badly left alone, so they are chosen here: tensors with one channel are kept
// in plain nchw (a blocked layout pads one channel to 16), and a transposed convolution's bias is added
// either inside the deconvolution or by a separate binary primitive (broadcast over the plane), whichever
// is faster for that layer, measured when the decoders are built. Wherever consecutive primitives chose
// different activation layouts a reorder primitive sits between them; it runs, and is timed, in every call.
//
// This header does not include oneDNN; dnnl_decoders.cpp is its own library with the project's default
// flags (as torch_decoders.cpp). Errors are std::runtime_error with a one-line message.
#include <cstddef>
#include <memory>
#include <string>

#include "maif/nets/architecture.hpp"

namespace maif::bench {

std::string dnnl_version();  // e.g. "2.6.3 (cpu runtime OMP, ISA avx512_core_bf16)"

class DnnlDecoders {
 public:
  // Reads `weights_path` as TorchDecoders does (architecture metadata, SHA-256 unless empty, shapes).
  // Runs oneDNN on one thread (its OpenMP runtime is asked for one).
  DnnlDecoders(const nets::Architecture& arch, const std::string& weights_path,
               const std::string& expected_sha256 = {});
  ~DnnlDecoders();
  DnnlDecoders(const DnnlDecoders&) = delete;
  DnnlDecoders& operator=(const DnnlDecoders&) = delete;

  std::size_t latent_size() const;
  std::size_t image_size() const;
  std::size_t joint_count() const;

  // image = g_v(z), joints = g_q(z).
  void forward(const float* z, float* image, float* joints) const;

  // One MAIF step's decoder work: both forwards at z, then
  // dz = J_v(z)^T image_cotangent + J_q(z)^T joint_cotangent. Inputs are copied into the primitives'
  // memories and dz out of them on each call (part of the timed work, as for libtorch).
  void forward_and_input_gradient(const float* z, const float* image_cotangent, const float* joint_cotangent,
                                  float* dz) const;

  // How each transposed convolution's bias was added ("binary" or "fused"), and the number of
  // activation reorders one call runs: what the tuning chose, for the benchmark's JSON.
  std::string tuning() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace maif::bench
