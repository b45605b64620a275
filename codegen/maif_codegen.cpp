// maif-codegen --weights W.safetensors --out DIR [--name IDENT] [--quantize int16|int8[,int8|int16]]
//              [--fc-int16-rows N]
//
// Turns a trained MVAE into the whole model the MAIF controller runs, as C++ with the weights baked in
// as read-only arrays (TFLite Micro's split): DIR/IDENT.hpp declares it, DIR/IDENT.cpp defines the
// values. The kernel takes the struct as its Model argument (kernel/include/maif/kernel/maif.hpp; the
// contract is the MaifStartupModel concept of model.hpp):
//
//   namespace maif::model { struct IDENT { ...; using visual_decoder = std::tuple<dec_v_0, ...>; }; }
//
// The input is validated first, by nets' own reader (safetensors.hpp, model_io.hpp), which also checks
// every tensor's shape against the architecture named in the file's metadata: a truncated file, a
// header that lies about offsets, a dtype other than F32, NaN/Inf values, a missing, unexpected or
// wrongly shaped tensor, an unknown architecture or missing metadata all give one line on stderr and
// exit status 1. The output then holds:
//   - per layer of all four networks (both decoders, both encoders) a struct with its LayerDesc
//     (literal; tests/maif checks it against nets/architecture.hpp) and its weight and bias in PyTorch
//     layout; the decoders' transposed convolutions also carry forward_weights, the same values
//     packed per output phase (maif/kernel/layer_desc.hpp), the layout the kernel's fast path reads
//     (its forward as is, its VJP transposed), so that no including translation unit repacks them;
//   - the normalisation statistics (joints, image), Sigma_q per joint and Sigma_v per pixel;
//   - the SHA-256 of the input file's bytes and the input's file name (never a path or a time), so the
//     same input gives the same output bytes wherever the build lives.
// Values are printed as C hex-float literals (%a), which round-trip bit for bit. The header holds only
// declarations and the small constants, so including it costs about a parse; the big arrays are
// compiled once, in IDENT.cpp. IDENT defaults to the architecture name; it must be a C++ identifier.
//
// --fc-int16-rows N (default 0 = off): a decoder FC layer of at least N weights also gets row_weights[]
// (int16) and row_scale[] (a power of two per row), which the float fast path reads in place of weight[]
// (int16_rows.hpp). For a firmware image that must fit its flash: mvae128's FC 256 -> 2048 is 2 MiB as
// float, 1 MiB as int16 rows (--gc-sections drops the unread float array). Off by default: the host
// build's step is no faster with it and the shipped model's figures are the float weights'.
//
// --quantize int16|int8 adds the integer form the fixed-point MAIF runs (quantize.hpp): per decoder
// layer qweight[] (int16_t or int8_t, PyTorch layout), weight_shift[] (a power-of-two scale per output
// channel), qbias[] with bias_fraction_bits, and for the model the pixel variances and their square
// roots as 16-bit words (sigma_v_sqrt_u16, sigma_v_sqrt_fraction_bits; the inverse-variance mode squares them). The float arrays stay, so the model is still the
// float kernel's (and the encoders, which run at start-up only, stay float). A second width in the
// list (--quantize int16,int8) adds struct IDENT_q8 (or IDENT_q16): derived from IDENT, it redeclares
// only the decoder layers' integer members, so one header and one object file carry both integer
// forms and the float arrays once.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "maif/atomic_file.hpp"
#include "maif/kernel/layer_desc.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/network.hpp"
#include "maif/nets/sha256.hpp"
#include "int16_rows.hpp"
#include "quantize.hpp"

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

template <class I>
void define_int_array(std::ostream& c, const char* type, const std::string& qualified, const std::vector<I>& values) {
  c << "alignas(64) const " << type << " " << qualified << "[" << values.size() << "] = {";
  for (std::size_t i = 0; i < values.size(); ++i)
    c << (i == 0 ? "" : ",") << (i % 16 == 0 ? "\n    " : " ") << static_cast<long long>(values[i]);
  c << "};\n\n";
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

// The declaration (header) and the definition (source) of a float array: the values live in the
// model's one object file, so including the header costs a parse of declarations only.
void declare_array(std::ostream& h, const char* indent, const std::string& name, std::size_t size) {
  h << indent << "alignas(64) static const float " << name << "[" << size << "];\n";
}

void define_array(std::ostream& c, const std::string& qualified, const std::vector<float>& values) {
  c << "alignas(64) const float " << qualified << "[" << values.size() << "] = {";
  for (std::size_t i = 0; i < values.size(); ++i)
    c << (i == 0 ? "" : ",") << (i % 8 == 0 ? "\n    " : " ") << hex_float(values[i]);
  c << "};\n\n";
}

std::string layer_desc_literal(const LayerDesc& l) {
  return std::string("maif::kernel::LayerDesc{maif::kernel::LayerKind::") + kind_name(l.kind) + ", " + shape3(l.in) +
         ", " + shape3(l.out) + ", " + std::to_string(l.kernel) + ", " + std::to_string(l.stride) + ", " +
         std::to_string(l.padding) + ", maif::kernel::Activation::" + activation_name(l.activation) + "}";
}

// One network: per layer a struct with its LayerDesc and its parameters, then the tuple alias. The
// decoders' transposed convolutions also get their weights packed per output phase (layer_desc.hpp),
// the layouts the kernel's fast path reads.
// The integer members of a quantised decoder layer (quantize.hpp).
void emit_quantized(std::ostream& h, std::ostream& c, const LayerDesc& l, const std::vector<float>& weight,
                    const std::vector<float>& bias, const std::string& qualified, int bits) {
  const maif::codegen::QuantizedLayer q = maif::codegen::quantize_layer(l, weight, bias, bits);
  const char* type = bits == 16 ? "std::int16_t" : "std::int8_t";
  h << "    // int" << bits << ": weight ~= qweight * 2^-weight_shift[output channel], bias ~= qbias * "
    << "2^-bias_fraction_bits\n";
  h << "    static constexpr int weight_bits = " << bits << ";\n";
  h << "    static constexpr std::int8_t weight_shift[" << q.weight_shift.size() << "] = {";
  for (std::size_t o = 0; o < q.weight_shift.size(); ++o) h << (o ? ", " : "") << q.weight_shift[o];
  h << "};\n";
  h << "    static constexpr int bias_fraction_bits = " << q.bias_fraction_bits << ";\n";
  h << "    alignas(64) static const " << type << " qweight[" << q.qweight.size() << "];\n";
  h << "    alignas(64) static const std::int32_t qbias[" << q.qbias.size() << "];\n";
  define_int_array(c, type, qualified + "qweight", q.qweight);
  define_int_array(c, "std::int32_t", qualified + "qbias", q.qbias);
}

// `using alias = std::tuple<layer structs...>;`, the decoder type the kernel reads.
void emit_tuple_alias(std::ostream& h, const char* alias, const std::vector<std::string>& layer_structs) {
  h << "  using " << alias << " = std::tuple<";
  for (std::size_t i = 0; i < layer_structs.size(); ++i) h << (i ? ", " : "") << layer_structs[i];
  h << ">;\n";
}

// A decoder FC layer's int16 rows (int16_rows.hpp) and their per-row power-of-two scales.
void emit_int16_rows(std::ostream& h, std::ostream& c, const LayerDesc& l, const std::vector<float>& weight,
                     const std::string& qualified) {
  const maif::codegen::Int16Rows r = maif::codegen::int16_rows(weight, l.out.size(), l.in.size());
  h << "    // int16 rows (maif/kernel/int16_rows.hpp): weight[o][i] ~= row_weights[o * in + i] * row_scale[o], a\n"
    << "    // power of two per row; the fast path reads these, the reference path weight[]\n";
  h << "    alignas(64) static const std::int16_t row_weights[" << r.weights.size() << "];\n";
  declare_array(h, "    ", "row_scale", r.scale.size());
  define_int_array(c, "std::int16_t", qualified + "row_weights", r.weights);
  define_array(c, qualified + "row_scale", r.scale);
}

void emit_network(std::ostream& h, std::ostream& c, const Input& in, const NetworkDesc& net, const std::string& ident,
                  const char* alias, bool packed, int quantize_bits = 0, std::size_t int16_rows_from = 0) {
  std::vector<std::string> layer_structs;
  for (std::size_t i = 0; i < net.count; ++i) {
    const LayerDesc& l = net[i];
    const std::string id = std::string(net.name) + "_" + std::to_string(i);
    const std::string qualified = ident + "::" + id + "::";
    layer_structs.push_back(id);
    h << "  // " << net.name << " layer " << i << ": " << kind_name(l.kind) << " " << shape3(l.in) << " -> "
      << shape3(l.out) << ", " << activation_name(l.activation) << "\n";
    h << "  struct " << id << " {\n";
    h << "    static constexpr maif::kernel::LayerDesc desc = " << layer_desc_literal(l) << ";\n";
    if (l.has_parameters()) {
      const std::vector<float>& weight = in.file.tensors.at(weight_name(net, i)).values;
      const std::vector<float>& bias = in.file.tensors.at(bias_name(net, i)).values;
      declare_array(h, "    ", "weight", weight.size());
      declare_array(h, "    ", "bias", bias.size());
      define_array(c, qualified + "weight", weight);
      define_array(c, qualified + "bias", bias);
      if (packed && l.kind == LayerKind::conv_transpose2d) {
        std::vector<float> forward(maif::kernel::conv_t_packed_size(l));
        maif::kernel::pack_conv_t_weights(l, weight, forward);
        declare_array(h, "    ", "forward_weights", forward.size());
        define_array(c, qualified + "forward_weights", forward);
      }
      if (packed && l.kind == LayerKind::fully_connected && int16_rows_from > 0 && weight.size() >= int16_rows_from)
        emit_int16_rows(h, c, l, weight, qualified);
      if (quantize_bits) emit_quantized(h, c, l, weight, bias, qualified, quantize_bits);
    }
    h << "  };\n";
  }
  emit_tuple_alias(h, alias, layer_structs);
  h << "\n";
}

// A further integer form of the same model (--quantize int16,int8: the second and later entries):
// struct IDENT_qB derives from IDENT, so the float arrays, encoders, statistics and pixel tables are
// IDENT's (defined once), and redeclares only each decoder layer's integer members and the tuples.
// The kernel sees a complete QuantizedMaifModel whose decoders carry B-bit weights.
void emit_variant(std::ostream& h, std::ostream& c, const Input& in, const std::string& ident, int bits) {
  const Architecture& a = in.model.model.arch;
  const std::string variant = ident + "_q" + std::to_string(bits);
  h << "// The same model with int" << bits << " decoder weights (maif-codegen --quantize ..., int" << bits
    << "): everything but\n"
    << "// the decoders' integer members is " << ident << "'s.\n"
    << "struct " << variant << " : " << ident << " {\n"
    << "  static constexpr std::string_view name = \"" << variant << "\";\n"
    << "  static constexpr int quantized_weight_bits = " << bits << ";\n\n";
  for (const auto& [net, alias] : {std::pair{&a.visual_decoder, "visual_decoder"}, std::pair{&a.proprio_decoder, "proprio_decoder"}}) {
    std::vector<std::string> layer_structs;
    for (std::size_t i = 0; i < net->count; ++i) {
      const LayerDesc& l = (*net)[i];
      const std::string id = std::string(net->name) + "_" + std::to_string(i);
      layer_structs.push_back(id);
      h << "  struct " << id << " : " << ident << "::" << id << " {\n";
      if (l.has_parameters())
        emit_quantized(h, c, l, in.file.tensors.at(weight_name(*net, i)).values,
                       in.file.tensors.at(bias_name(*net, i)).values, variant + "::" + id + "::", bits);
      h << "  };\n";
    }
    emit_tuple_alias(h, alias, layer_structs);
  }
  h << "};\n\n";
}

std::string small_array(const std::vector<float>& values) {
  std::string s = "{";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + hex_float(values[i]);
  return s + "}";
}

struct Generated {
  std::string header, source;
};

Generated generate(const Input& in, const std::string& ident, const std::string& source_name,
                   const std::vector<int>& quantize, std::size_t int16_rows_from) {
  const int quantize_bits = quantize.empty() ? 0 : quantize.front();
  const Architecture& a = in.model.model.arch;
  const Normalisation& s = in.model.normalisation;
  const std::string arch_name(a.name);
  std::ostringstream h, c;
  h << "// Generated by maif-codegen from " << source_name << ". Do not edit: regenerate.\n"
    << "// The MVAE of architecture '" << arch_name << "' as the MAIF kernel runs it (maif/kernel/maif.hpp,\n"
    << "// a MaifStartupModel of maif/kernel/model.hpp): both decoders, both encoders (the start-up estimate\n"
    << "// of z), the normalisation and the sensory variances. Layouts as maif/kernel/layer_desc.hpp\n"
    << "// (PyTorch's, plus the decoders' transposed-convolution weights packed per output phase).\n"
    << "// This header declares; the values are defined once, in " << ident << ".cpp (link its object file).\n"
    << "#pragma once\n#include <cstddef>\n#include <cstdint>\n#include <string_view>\n#include <tuple>\n\n"
    << "#include \"maif/kernel/layer_desc.hpp\"\n\nnamespace maif::model {\n\n"
    << "struct " << ident << " {\n"
    << "  static constexpr std::string_view name = \"" << ident << "\";\n"
    << "  static constexpr std::string_view architecture = \"" << arch_name << "\";\n"
    << "  static constexpr std::string_view weights_file = \"" << source_name << "\";\n"
    << "  static constexpr std::string_view weights_sha256 = \"" << in.sha256 << "\";\n"
    << "  static constexpr std::string_view dataset_sha256 = \"" << in.model.dataset_sha256 << "\";\n"
    << "  // The camera the training images came from: samples per pixel side (plant::CameraConfig::\n"
    << "  // supersampling); the frames fed to this model must come from the same camera.\n"
    << "  static constexpr int camera_supersampling = " << in.model.camera_supersampling << ";\n"
    << "  // Whether the training frames' arm carried the Franka hand; the arm in the loop must match.\n"
    << "  static constexpr bool hand = " << (in.model.hand ? "true" : "false") << ";\n\n"
    << "  static constexpr std::size_t joint_count = " << joint_count << ";\n"
    << "  static constexpr maif::kernel::Shape3 latent{" << a.latent.c << ", " << a.latent.h << ", " << a.latent.w
    << "};\n"
    << "  static constexpr std::size_t latent_size = " << a.latent_size() << ";\n"
    << "  static constexpr std::size_t image_height = " << a.image_height << ";\n"
    << "  static constexpr std::size_t image_width = " << a.image_width << ";\n"
    << "  static constexpr std::size_t image_size = " << a.image_size() << ";\n"
    << "  // Multiply-adds of one forward pass of both decoders (the input-VJP costs about as much again)\n"
    << "  // and of both encoders (start-up only).\n"
    << "  static constexpr std::uint64_t decoder_multiply_adds = " << a.decoder_multiply_adds() << "ULL;\n"
    << "  static constexpr std::uint64_t encoder_multiply_adds = " << a.encoder_multiply_adds() << "ULL;\n\n";
  if (a.fusion == maif::nets::Fusion::precision_sensor)  // written only for it: other headers keep their bytes
    h << "  // Sensor-only precision fusion: the joint encoder's second output block is logscale_q and the\n"
      << "  // joint expert's variance is sd^2 exp(logscale_q) + exp(joint_logvar_floor) (maif/kernel/encoder.hpp).\n"
      << "  static constexpr float joint_logvar_floor = " << hex_float(static_cast<float>(maif::nets::sensor_fusion_logvar_floor))
      << ";\n\n";
  h
    << "  // Joints: dec_q predicts normalised joints q_n = (q - q_mean) / q_std, so q = q_mean + q_std q_n [rad];\n"
    << "  // enc_q reads q_n.\n"
    << "  static constexpr float q_mean[" << s.q_mean.size() << "] = "
    << small_array(std::vector<float>(s.q_mean.begin(), s.q_mean.end())) << ";\n"
    << "  static constexpr float q_std[" << s.q_std.size() << "] = "
    << small_array(std::vector<float>(s.q_std.begin(), s.q_std.end())) << ";\n"
    << "  // Images: dec_v predicts [0,1] intensities directly; enc_v reads (I - image_mean) / image_std.\n"
    << "  static constexpr float image_mean = " << hex_float(s.image_mean) << ";\n"
    << "  static constexpr float image_std = " << hex_float(s.image_std) << ";\n"
    << "  // Sensory variances of the training data, from which the kernel's precisions follow: per joint\n"
    << "  // [rad^2] and per pixel ([0,1] intensity^2, row-major H x W; background pixels that never change\n"
    << "  // have 0).\n"
    << "  static constexpr float sigma_q[" << s.sigma_q.size() << "] = "
    << small_array(std::vector<float>(s.sigma_q.begin(), s.sigma_q.end())) << ";\n";
  declare_array(h, "  ", "sigma_v", s.sigma_v.size());
  h << "  // sqrt(sigma_v) per pixel (IEEE float square roots, correctly rounded): the kernel's std-mask\n"
    << "  // pixel precision reads it from read-only data instead of computing a table at start-up.\n";
  declare_array(h, "  ", "sigma_v_sqrt", s.sigma_v.size());
  const maif::codegen::PixelRootTable roots =
      quantize_bits ? maif::codegen::pixel_root_table(s.sigma_v) : maif::codegen::PixelRootTable{};
  if (quantize_bits) {
    h << "  // --quantize int" << quantize_bits << ": sqrt(sigma_v) as 16-bit words with sigma_v_sqrt_fraction_bits\n"
      << "  // fraction bits (sqrt in double, rounded to nearest; the most that keep the largest root in 16 bits),\n"
      << "  // which the fixed-point kernel widens to its Q1.30 pixel weights (pixel_fraction_bits) by a shift;\n"
      << "  // the inverse-variance mode squares it (one table, not two: 2 bytes a pixel of flash).\n"
      << "  static constexpr int quantized_weight_bits = " << quantize_bits << ";\n"
      << "  static constexpr int pixel_fraction_bits = 30;\n"
      << "  static constexpr int sigma_v_sqrt_fraction_bits = " << roots.fraction_bits << ";\n"
      << "  alignas(64) static const std::uint16_t sigma_v_sqrt_u16[" << s.sigma_v.size() << "];\n";
  }
  h << "\n";
  c << "// Generated by maif-codegen from " << source_name << ". Do not edit: regenerate.\n"
    << "// The values of the arrays that " << ident << ".hpp declares.\n"
    << "#include \"maif/model/" << ident << ".hpp\"\n\nnamespace maif::model {\n\n";
  define_array(c, ident + "::sigma_v", s.sigma_v);
  std::vector<float> sigma_v_sqrt(s.sigma_v.size());
  for (std::size_t p = 0; p < s.sigma_v.size(); ++p) sigma_v_sqrt[p] = std::sqrt(s.sigma_v[p]);
  define_array(c, ident + "::sigma_v_sqrt", sigma_v_sqrt);
  if (quantize_bits) {
    define_int_array(c, "std::uint16_t", ident + "::sigma_v_sqrt_u16", roots.value);
  }
  emit_network(h, c, in, a.visual_decoder, ident, "visual_decoder", true, quantize_bits, int16_rows_from);
  emit_network(h, c, in, a.proprio_decoder, ident, "proprio_decoder", true, quantize_bits, int16_rows_from);
  emit_network(h, c, in, a.visual_encoder, ident, "visual_encoder", false);
  emit_network(h, c, in, a.proprio_encoder, ident, "proprio_encoder", false);
  h << "};\n\n";
  for (std::size_t v = 1; v < quantize.size(); ++v) emit_variant(h, c, in, ident, quantize[v]);
  h << "}  // namespace maif::model\n";
  c << "}  // namespace maif::model\n";
  return {h.str(), c.str()};
}

// Writes `text` to `path` through a temporary file, so that a kill never leaves a half file that
// reads as valid. False (with a message) on failure.
bool write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    o << text;
    o.flush();
    if (!o) {
      std::fprintf(stderr, "maif-codegen: cannot write %s\n", tmp.c_str());
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::fprintf(stderr, "maif-codegen: cannot rename %s: %s\n", tmp.c_str(), ec.message().c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"maif-codegen: MVAE decoders with baked-in weights as a C++ header"};
  std::string weights, out_dir, ident;
  app.add_option("--weights", weights, "model file (.safetensors) written by maif train")->required();
  app.add_option("--out", out_dir, "output directory (the header is DIR/NAME.hpp)")->required();
  app.add_option("--name", ident, "C++ name of the model struct (default: the architecture name)");
  std::vector<std::string> quantize;
  app.add_option("--quantize", quantize,
                 "also emit integer decoder weights (int16 or int8; quantize.hpp); a list (int16,int8) adds "
                 "each further width as a derived model IDENT_q8 / IDENT_q16")
      ->delimiter(',')
      ->check(CLI::IsMember({"int16", "int8"}));
  long long int16_rows_from = 0;
  app.add_option("--fc-int16-rows", int16_rows_from,
                 "decoder FC layers with at least this many weights also carry them as int16 rows with a "
                 "power-of-two scale per row, which the fast path reads (half the flash; int16_rows.hpp); "
                 "0 (the default) turns it off")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            if (v.empty() || v.size() > 12 || v.find_first_not_of("0123456789") != std::string::npos)
              return "must be a whole number of weights >= 0 (0: off), not '" + v + "'";
            return "";
          },
          "COUNT"))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // one line, as every other error of this tool
    std::fprintf(stderr, "maif-codegen: %s\n", e.what());
    return 1;
  }
  try {
    const Input in = read_input(weights);
    if (ident.empty()) ident = std::string(in.model.model.arch.name);
    if (!is_identifier(ident)) {
      std::fprintf(stderr, "maif-codegen: --name '%s' is not a C++ identifier\n", ident.c_str());
      return 1;
    }
    std::vector<int> quantize_bits;
    for (const std::string& q : quantize) {
      const int bits = q == "int16" ? 16 : 8;
      if (std::find(quantize_bits.begin(), quantize_bits.end(), bits) != quantize_bits.end()) {
        std::fprintf(stderr, "maif-codegen: --quantize lists %s twice\n", q.c_str());
        return 1;
      }
      quantize_bits.push_back(bits);
    }
    const Generated g =
        generate(in, ident, std::filesystem::path(weights).filename().string(), quantize_bits,
                 static_cast<std::size_t>(int16_rows_from));
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) {
      std::fprintf(stderr, "maif-codegen: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
      return 1;
    }
    // The source first: a header is only ever next to the values it declares.
    const std::filesystem::path base = std::filesystem::path(out_dir) / ident;
    if (!write_atomically(base.string() + ".cpp", g.source)) return 1;
    if (!write_atomically(base.string() + ".hpp", g.header)) return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif-codegen: %s\n", e.what());
    return 1;
  }
  return 0;
}
