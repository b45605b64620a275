#include "maif/nets/model_io.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

namespace maif::nets {
namespace {

std::vector<std::int64_t> shape_of(const LayerDesc& l) {
  const auto s = l.weight_shape();
  return std::vector<std::int64_t>(s.begin(), s.begin() + l.weight_rank());
}

template <class Fn>
void for_each_parameter(const Architecture& arch, Fn&& fn) {  // fn(net index, layer index, desc)
  const NetworkDesc* nets[4] = {&arch.visual_encoder, &arch.proprio_encoder, &arch.visual_decoder,
                                &arch.proprio_decoder};
  for (std::size_t n = 0; n < 4; ++n)
    for (std::size_t l = 0; l < nets[n]->count; ++l)
      if ((*nets[n])[l].has_parameters()) fn(n, l, *nets[n]);
}

Tensor tensor_of(const std::vector<std::int64_t>& shape, const float* data, std::size_t count) {
  return Tensor{shape, std::vector<float>(data, data + count)};
}

void put_parameters(SafetensorsFile& f, const Architecture& arch, const MvaeGradients<float>& p,
                    const std::string& prefix) {
  for_each_parameter(arch, [&](std::size_t n, std::size_t l, const NetworkDesc& net) {
    const LayerParameters<float>& lp = p[n][l];
    f.tensors[prefix + weight_name(net, l)] =
        tensor_of(shape_of(net[l]), lp.weight.data(), static_cast<std::size_t>(lp.weight.size()));
    f.tensors[prefix + bias_name(net, l)] =
        tensor_of({static_cast<std::int64_t>(net[l].bias_count())}, lp.bias.data(),
                  static_cast<std::size_t>(lp.bias.size()));
  });
}

MvaeGradients<float> parameters_of(const Mvae<float>& m) {
  return {m.enc_v.layers, m.enc_q.layers, m.dec_v.layers, m.dec_q.layers};
}

const Tensor& need(const SafetensorsFile& f, const std::string& name, const std::vector<std::int64_t>& shape,
                   const std::string& where) {
  const auto it = f.tensors.find(name);
  if (it == f.tensors.end()) throw SafetensorsError(where + "missing tensor '" + name + "'");
  if (it->second.shape != shape) {
    auto str = [](const std::vector<std::int64_t>& s) {
      std::string r = "[";
      for (std::size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
      return r + "]";
    };
    throw SafetensorsError(where + "tensor '" + name + "' has shape " + str(it->second.shape) +
                           ", the architecture needs " + str(shape));
  }
  return it->second;
}

void take_parameters(const SafetensorsFile& f, const Architecture& arch, MvaeGradients<float>& p,
                     const std::string& prefix, const std::string& where) {
  for_each_parameter(arch, [&](std::size_t n, std::size_t l, const NetworkDesc& net) {
    const Tensor& w = need(f, prefix + weight_name(net, l), shape_of(net[l]), where);
    const Tensor& b = need(f, prefix + bias_name(net, l), {static_cast<std::int64_t>(net[l].bias_count())}, where);
    std::memcpy(p[n][l].weight.data(), w.values.data(), 4 * w.values.size());
    std::memcpy(p[n][l].bias.data(), b.values.data(), 4 * b.values.size());
  });
}

const std::string& meta(const SafetensorsFile& f, const std::string& key, const std::string& where) {
  const auto it = f.metadata.find(key);
  if (it == f.metadata.end()) throw SafetensorsError(where + "metadata lacks '" + key + "'");
  return it->second;
}

nlohmann::json parse_meta(const SafetensorsFile& f, const std::string& key, const std::string& where) {
  try {
    return nlohmann::json::parse(meta(f, key, where));
  } catch (const nlohmann::json::exception&) {
    throw SafetensorsError(where + "metadata '" + key + "' is not valid JSON");
  }
}

std::array<float, 7> seven(const SafetensorsFile& f, const std::string& key, const std::string& where) {
  const nlohmann::json j = parse_meta(f, key, where);
  if (!j.is_array() || j.size() != 7) throw SafetensorsError(where + "metadata '" + key + "' is not 7 numbers");
  std::array<float, 7> out{};
  for (std::size_t i = 0; i < 7; ++i) {
    if (!j[i].is_number()) throw SafetensorsError(where + "metadata '" + key + "' is not 7 numbers");
    out[i] = static_cast<float>(j[i].get<double>());
  }
  return out;
}

float number(const SafetensorsFile& f, const std::string& key, const std::string& where) {
  const nlohmann::json j = parse_meta(f, key, where);
  if (!j.is_number()) throw SafetensorsError(where + "metadata '" + key + "' is not a number");
  return static_cast<float>(j.get<double>());
}

// A non-negative decimal integer <= max, digits only (std::stoll would take "-1", " 7" or "7abc").
std::int64_t count(const SafetensorsFile& f, const std::string& key, const std::string& where, std::int64_t max) {
  const std::string& text = meta(f, key, where);
  std::int64_t v = 0;
  bool ok = !text.empty() && text.size() <= 18;
  for (char ch : text) {
    ok = ok && ch >= '0' && ch <= '9';
    if (ok) v = 10 * v + (ch - '0');
  }
  if (!ok || v > max) throw SafetensorsError(where + "metadata '" + key + "' is not a non-negative integer: '" + text + "'");
  return v;
}

std::string json_array(const std::array<float, 7>& a) {
  nlohmann::json j = nlohmann::json::array();
  for (float v : a) j.push_back(static_cast<double>(v));
  return j.dump();
}

TrainedModel read_model(const SafetensorsFile& f, const std::string& what, bool checkpoint,
                        const Architecture* given) {
  const std::string where = "model " + what + ": ";
  if (meta(f, "format", where) != model_format)
    throw SafetensorsError(where + "format '" + meta(f, "format", where) + "', expected '" + model_format + "'");
  Architecture arch{};
  const std::string& name = meta(f, "architecture", where);
  if (given) {
    if (name != given->name)
      throw SafetensorsError(where + "architecture '" + name + "', expected '" + std::string(given->name) + "'");
    arch = *given;
  } else if (!find_architecture(name, arch)) {
    throw SafetensorsError(where + "unknown architecture '" + name + "'");
  }
  std::set<std::string> allowed;
  for (const TensorSpec& s : expected_tensors(arch)) {
    allowed.insert(s.name);
    if (checkpoint) {
      allowed.insert("adam.m." + s.name);
      allowed.insert("adam.v." + s.name);
    }
  }
  for (const auto& [n, t] : f.tensors)
    if (!allowed.count(n)) throw SafetensorsError(where + "unexpected tensor '" + n + "' for architecture " + name);

  TrainedModel m{make_mvae<float>(arch, 0), {}, meta(f, "dataset_sha256", where), {}};
  MvaeGradients<float> p = parameters_of(m.model);
  take_parameters(f, arch, p, "", where);
  m.model.enc_v.layers = p[0];
  m.model.enc_q.layers = p[1];
  m.model.dec_v.layers = p[2];
  m.model.dec_q.layers = p[3];
  Normalisation& s = m.normalisation;
  s.q_mean = seven(f, "q_mean", where);
  s.q_std = seven(f, "q_std", where);
  s.image_mean = number(f, "image_mean", where);
  s.image_std = number(f, "image_std", where);
  for (float v : s.q_std)
    if (!(v > 0)) throw SafetensorsError(where + "q_std must be positive");
  if (!(s.image_std > 0)) throw SafetensorsError(where + "image_std must be positive");
  const Tensor& sq = need(f, "sigma_q", {joint_count}, where);
  std::copy(sq.values.begin(), sq.values.end(), s.sigma_q.begin());
  s.sigma_v = need(f, "sigma_v", {arch.image_height, arch.image_width}, where).values;
  m.training = parse_meta(f, "training", where);
  if (const auto it = f.metadata.find("camera_supersampling"); it != f.metadata.end()) {
    const std::string& text = it->second;
    if (text.size() != 1 || text[0] < '1' || text[0] > '8')
      throw SafetensorsError(where + "camera_supersampling must be an integer 1..8, got '" + text + "'");
    m.camera_supersampling = text[0] - '0';
  }
  if (const auto it = f.metadata.find("hand"); it != f.metadata.end()) {
    if (it->second != "on" && it->second != "off")
      throw SafetensorsError(where + "hand must be 'on' or 'off', got '" + it->second + "'");
    m.hand = it->second == "on";
  }
  return m;
}

}  // namespace

std::vector<TensorSpec> expected_tensors(const Architecture& arch) {
  std::vector<TensorSpec> specs;
  for_each_parameter(arch, [&](std::size_t, std::size_t l, const NetworkDesc& net) {
    specs.push_back({weight_name(net, l), shape_of(net[l])});
    specs.push_back({bias_name(net, l), {static_cast<std::int64_t>(net[l].bias_count())}});
  });
  specs.push_back({"sigma_q", {joint_count}});
  specs.push_back({"sigma_v", {arch.image_height, arch.image_width}});
  return specs;
}

SafetensorsFile to_safetensors(const TrainedModel& m) {
  const Architecture& arch = m.model.arch;
  const Normalisation& s = m.normalisation;
  if (s.sigma_v.size() != arch.image_size())
    throw SafetensorsError("save model: sigma_v has " + std::to_string(s.sigma_v.size()) + " values, image has " +
                           std::to_string(arch.image_size()) + " pixels");
  SafetensorsFile f;
  put_parameters(f, arch, parameters_of(m.model), "");
  f.tensors["sigma_q"] = tensor_of({joint_count}, s.sigma_q.data(), 7);
  f.tensors["sigma_v"] = tensor_of({arch.image_height, arch.image_width}, s.sigma_v.data(), s.sigma_v.size());
  f.metadata["format"] = model_format;
  f.metadata["architecture"] = std::string(arch.name);
  f.metadata["q_mean"] = json_array(s.q_mean);
  f.metadata["q_std"] = json_array(s.q_std);
  f.metadata["image_mean"] = nlohmann::json(static_cast<double>(s.image_mean)).dump();
  f.metadata["image_std"] = nlohmann::json(static_cast<double>(s.image_std)).dump();
  f.metadata["image_output"] = "intensity";
  f.metadata["joint_output"] = "normalised";
  f.metadata["dataset_sha256"] = m.dataset_sha256;
  f.metadata["training"] = m.training.dump();
  if (m.camera_supersampling < 1 || m.camera_supersampling > 8)
    throw SafetensorsError("save model: camera_supersampling must be 1..8, got " +
                           std::to_string(m.camera_supersampling));
  f.metadata["camera_supersampling"] = std::to_string(m.camera_supersampling);
  f.metadata["hand"] = m.hand ? "on" : "off";
  return f;
}

SafetensorsFile to_safetensors(const Checkpoint& c) {
  SafetensorsFile f = to_safetensors(c.trained);
  put_parameters(f, c.trained.model.arch, c.adam.m, "adam.m.");
  put_parameters(f, c.trained.model.arch, c.adam.v, "adam.v.");
  f.metadata["adam_steps"] = std::to_string(c.adam.steps);
  f.metadata["epochs_done"] = std::to_string(c.epochs_done);
  if (c.batches_done > 0) {
    f.metadata["batches_done"] = std::to_string(c.batches_done);
    f.metadata["epoch_sums"] = nlohmann::json{{"image", c.epoch_sums.image}, {"joint", c.epoch_sums.joint},
                                              {"kl", c.epoch_sums.kl},       {"samples", c.epoch_sums.samples},
                                              {"running", c.running_loss}}
                                   .dump();
  }
  return f;
}

TrainedModel model_from_safetensors(const SafetensorsFile& f, const std::string& what, const Architecture* arch) {
  return read_model(f, what, false, arch);
}

Checkpoint checkpoint_from_safetensors(const SafetensorsFile& f, const std::string& what, const Architecture* arch) {
  const std::string where = "checkpoint " + what + ": ";
  Checkpoint c{read_model(f, what, true, arch), {}, 0, 0, {}, 0};
  c.adam = make_adam_state(c.trained.model);
  take_parameters(f, c.trained.model.arch, c.adam.m, "adam.m.", where);
  take_parameters(f, c.trained.model.arch, c.adam.v, "adam.v.", where);
  c.adam.steps = count(f, "adam_steps", where, std::numeric_limits<std::int64_t>::max());
  c.epochs_done = static_cast<int>(count(f, "epochs_done", where, std::numeric_limits<int>::max()));
  if (f.metadata.count("batches_done")) {
    c.batches_done = static_cast<std::size_t>(count(f, "batches_done", where, std::numeric_limits<std::int64_t>::max()));
    const nlohmann::json s = parse_meta(f, "epoch_sums", where);
    auto field = [&](const char* key) {
      if (!s.is_object() || !s.contains(key) || !s[key].is_number() || !std::isfinite(s[key].get<double>()))
        throw SafetensorsError(where + "metadata 'epoch_sums' needs finite numbers image, joint, kl, samples, running");
      return s[key].get<double>();
    };
    c.epoch_sums.image = field("image");
    c.epoch_sums.joint = field("joint");
    c.epoch_sums.kl = field("kl");
    c.running_loss = field("running");
    if (!s["samples"].is_number_unsigned()) throw SafetensorsError(where + "metadata 'epoch_sums' samples is not a count");
    c.epoch_sums.samples = s["samples"].get<std::size_t>();
  }
  return c;
}

void save_model(const std::string& path, const TrainedModel& m) { write_safetensors(path, to_safetensors(m)); }
TrainedModel load_model(const std::string& path, const Architecture* arch) {
  return model_from_safetensors(read_safetensors(path), path, arch);
}

void save_checkpoint(const std::string& path, const Checkpoint& c) { write_safetensors(path, to_safetensors(c)); }

Checkpoint load_checkpoint(const std::string& path, const Architecture* arch) {
  return checkpoint_from_safetensors(read_safetensors(path), path, arch);
}

std::string known_architectures() {
  std::string list;
  for (const std::string_view name : architecture_names) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}

}  // namespace maif::nets
