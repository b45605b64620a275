#pragma once
// The model file both anchors of maif-bench (torch_decoders, dnnl_decoders) load their decoders from:
// the safetensors file the generated model header was made from, checked before use.
#include <string>
#include <vector>

#include "maif/nets/architecture.hpp"
#include "maif/nets/safetensors.hpp"

namespace maif::bench {

// Reads `path` after checking its SHA-256 against `expected_sha256` (unless empty) and that its
// "architecture" metadata names `arch`. Errors: std::runtime_error starting with `what`.
nets::SafetensorsFile open_decoder_file(const nets::Architecture& arch, const std::string& path,
                                        const std::string& expected_sha256, const std::string& what);

// The values of tensor `name` (layer `d`'s weight, or its bias if `bias`), after checking that its
// shape is the one the architecture gives (PyTorch's layout, which is the file's).
const std::vector<float>& decoder_tensor(const nets::SafetensorsFile& file, const std::string& name,
                                         const nets::LayerDesc& d, bool bias, const std::string& what);

}  // namespace maif::bench
