// maif-codegen --weights W.safetensors --out DIR [--name IDENT]
//
// Bakes the two decoders of a trained MVAE into one self-contained C++ header, DIR/IDENT.hpp, that the
// MAIF kernel takes as a template argument (kernel/include/maif/kernel/maif.hpp):
//
//   namespace maif::model { struct IDENT { ...; using visual_decoder = std::tuple<dec_v_0, ...>; }; }
//
// The input is validated first, by nets' own reader (safetensors.hpp, model_io.hpp): a truncated file,
// a header that lies about offsets, a dtype other than F32, NaN/Inf values, a missing, unexpected or
// wrongly shaped tensor, an unknown architecture or missing metadata all give one line on stderr and
// exit status 1. The header then holds, for the architecture named in the file's metadata:
//   - per decoder layer a struct with its LayerDesc (literal, and static_assert-ed equal to
//     architecture.hpp's, so weights and architecture cannot drift apart silently) and its weight and
//     bias as `static constexpr float` arrays in PyTorch layout, printed as C hex-float literals (%a),
//     which round-trip bit for bit;
//   - the normalisation statistics, Sigma_q per joint and Sigma_v per pixel from the file's metadata;
//   - the SHA-256 of the input file's bytes and the input's file name (never a path or a time), so the
//     same input gives the same output bytes wherever the build lives.
// Encoders are not emitted: the kernel never runs them (start-up encoding happens outside, with nets).
// IDENT defaults to the architecture name; it must be a C++ identifier.
#include <CLI/CLI.hpp>
#include <cctype>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "maif/atomic_file.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/network.hpp"
#include "maif/nets/sha256.hpp"

namespace {

using namespace maif::nets;

const char* kind_name(LayerKind k) {
  switch (k) {
    case LayerKind::fully_connected: return "fully_connected";
    case LayerKind::conv2d: return "conv2d";
    case LayerKind::conv_transpose2d: return "conv_transpose2d";
    case LayerKind::max_pool2: return "max_pool2";
    case LayerKind::avg_pool2: return "avg_pool2";
  }
  return "?";
}

const char* activation_name(Activation a) {
  switch (a) {
    case Activation::identity: return "identity";
    case Activation::relu: return "relu";
    case Activation::sigmoid: return "sigmoid";
    case Activation::tanh_relu: return "tanh_relu";
  }
  return "?";
}

// A float as a C hex-float literal: exact, and independent of the locale.
std::string hex_float(float v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%af", static_cast<double>(v));
  return buf;
}

void emit_array(std::ostream& o, const char* indent, const char* name, const std::vector<float>& values) {
  o << indent << "static constexpr float " << name << "[" << values.size() << "] = {";
  for (std::size_t i = 0; i < values.size(); ++i) {
    o << (i == 0 ? "" : ",") << (i % 8 == 0 ? std::string("\n") + indent + "    " : std::string(" ")) << hex_float(values[i]);
  }
  o << "};\n";
}

std::string shape3(const Shape3& s) {
  return "{" + std::to_string(s.c) + ", " + std::to_string(s.h) + ", " + std::to_string(s.w) + "}";
}

bool is_identifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

struct Input {
  SafetensorsFile file;
  TrainedModel model;
  std::string sha256;
};

Input read_input(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SafetensorsError("cannot open " + path);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(raw.size());
  std::memcpy(bytes.data(), raw.data(), raw.size());
  Input input;
  input.file = decode_safetensors(bytes, path);
  input.model = model_from_safetensors(input.file, path);
  input.sha256 = sha256_hex(bytes);
  return input;
}

void emit_network(std::ostream& o, std::ostream& checks, const Input& in, const NetworkDesc& net,
                  const std::string& ident, const std::string& arch_name, const char* member, const char* alias) {
  std::vector<std::string> layer_structs;
  for (std::size_t i = 0; i < net.count; ++i) {
    const LayerDesc& l = net[i];
    const std::string id = std::string(net.name) + "_" + std::to_string(i);
    layer_structs.push_back(id);
    o << "  // " << net.name << " layer " << i << ": " << kind_name(l.kind) << " " << shape3(l.in) << " -> "
      << shape3(l.out) << ", " << activation_name(l.activation) << "\n";
    o << "  struct " << id << " {\n";
    o << "    static constexpr maif::nets::LayerDesc desc{maif::nets::LayerKind::" << kind_name(l.kind) << ", "
      << shape3(l.in) << ", " << shape3(l.out) << ", " << l.kernel << ", " << l.stride << ", " << l.padding
      << ", maif::nets::Activation::" << activation_name(l.activation) << "};\n";
    checks << "static_assert(same_layer(" << ident << "::" << id << "::desc, maif::nets::" << arch_name << "()." << member
           << ".layers[" << i << "]),\n              \"" << ident << ": the weights were made for another version of architecture \"\n              \"" << arch_name << "\");\n";
    if (l.has_parameters()) {
      emit_array(o, "    ", "weight", in.file.tensors.at(weight_name(net, i)).values);
      emit_array(o, "    ", "bias", in.file.tensors.at(bias_name(net, i)).values);
    }
    o << "  };\n";
  }
  o << "  using " << alias << " = std::tuple<";
  for (std::size_t i = 0; i < layer_structs.size(); ++i) o << (i ? ", " : "") << layer_structs[i];
  o << ">;\n\n";
}

std::string generate(const Input& in, const std::string& ident, const std::string& source_name) {
  const Architecture& a = in.model.model.arch;
  const Normalisation& s = in.model.normalisation;
  const std::string arch_name(a.name);
  std::ostringstream o;
  o << "// Generated by maif-codegen from " << source_name << ". Do not edit: regenerate.\n"
    << "// The MVAE decoders of architecture '" << arch_name << "' with their weights baked in, for the MAIF\n"
    << "// kernel (maif/kernel/maif.hpp). Layouts as maif/nets/architecture.hpp (PyTorch's).\n"
    << "#pragma once\n#include <cstddef>\n#include <cstdint>\n#include <string_view>\n#include <tuple>\n\n"
    << "#include \"maif/nets/architecture.hpp\"\n\nnamespace maif::model {\n\n"
    << "struct " << ident << " {\n"
    << "  static constexpr std::string_view name = \"" << ident << "\";\n"
    << "  static constexpr std::string_view architecture = \"" << arch_name << "\";\n"
    << "  static constexpr std::string_view weights_file = \"" << source_name << "\";\n"
    << "  static constexpr std::string_view weights_sha256 = \"" << in.sha256 << "\";\n"
    << "  static constexpr std::string_view dataset_sha256 = \"" << in.model.dataset_sha256 << "\";\n\n"
    << "  static constexpr std::size_t joint_count = " << joint_count << ";\n"
    << "  static constexpr maif::nets::Shape3 latent{" << a.latent.c << ", " << a.latent.h << ", " << a.latent.w
    << "};\n"
    << "  static constexpr std::size_t latent_size = " << a.latent_size() << ";\n"
    << "  static constexpr std::size_t image_height = " << a.image_height << ";\n"
    << "  static constexpr std::size_t image_width = " << a.image_width << ";\n"
    << "  static constexpr std::size_t image_size = " << a.image_size() << ";\n"
    << "  // Multiply-adds of one forward pass of both decoders (the input-VJP costs about as much again).\n"
    << "  static constexpr std::uint64_t decoder_multiply_adds = " << a.decoder_multiply_adds() << "ULL;\n\n"
    << "  // Joints: dec_q predicts normalised joints q_n = (q - q_mean) / q_std, so q = q_mean + q_std q_n [rad].\n";
  emit_array(o, "  ", "q_mean", std::vector<float>(s.q_mean.begin(), s.q_mean.end()));
  emit_array(o, "  ", "q_std", std::vector<float>(s.q_std.begin(), s.q_std.end()));
  o << "  // Images: dec_v predicts [0,1] intensities directly. The encoder input (not used here) is\n"
    << "  // (I - image_mean) / image_std.\n"
    << "  static constexpr float image_mean = " << hex_float(s.image_mean) << ";\n"
    << "  static constexpr float image_std = " << hex_float(s.image_std) << ";\n"
    << "  // Sensory variances of the training data: per joint [rad^2] and per pixel ([0,1] intensity^2,\n"
    << "  // row-major H x W; background pixels that never change have 0).\n";
  emit_array(o, "  ", "sigma_q", std::vector<float>(s.sigma_q.begin(), s.sigma_q.end()));
  emit_array(o, "  ", "sigma_v", s.sigma_v);
  o << "\n";
  std::ostringstream checks;
  emit_network(o, checks, in, a.visual_decoder, ident, arch_name, "visual_decoder", "visual_decoder");
  emit_network(o, checks, in, a.proprio_decoder, ident, arch_name, "proprio_decoder", "proprio_decoder");
  o << "};\n\n"
    << "#ifndef MAIF_MODEL_SAME_LAYER\n#define MAIF_MODEL_SAME_LAYER\n"
    << "constexpr bool same_layer(const maif::nets::LayerDesc& x, const maif::nets::LayerDesc& y) {\n"
    << "  return x.kind == y.kind && x.in == y.in && x.out == y.out && x.kernel == y.kernel &&\n"
    << "         x.stride == y.stride && x.padding == y.padding && x.activation == y.activation;\n}\n#endif\n"
    << checks.str() << "\n}  // namespace maif::model\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"maif-codegen: MVAE decoders with baked-in weights as a C++ header"};
  std::string weights, out_dir, ident;
  app.add_option("--weights", weights, "model file (.safetensors) written by maif train")->required();
  app.add_option("--out", out_dir, "output directory (the header is DIR/NAME.hpp)")->required();
  app.add_option("--name", ident, "C++ name of the model struct (default: the architecture name)");
  CLI11_PARSE(app, argc, argv);
  try {
    const Input in = read_input(weights);
    if (ident.empty()) ident = std::string(in.model.model.arch.name);
    if (!is_identifier(ident)) {
      std::fprintf(stderr, "maif-codegen: --name '%s' is not a C++ identifier\n", ident.c_str());
      return 1;
    }
    const std::string text = generate(in, ident, std::filesystem::path(weights).filename().string());
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) {
      std::fprintf(stderr, "maif-codegen: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
      return 1;
    }
    const std::string path = (std::filesystem::path(out_dir) / (ident + ".hpp")).string();
    maif::write_file_atomically(path, text);  // never leaves a half-written header behind
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif-codegen: %s\n", e.what());
    return 1;
  }
  return 0;
}
