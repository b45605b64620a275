// safetensors: round trip (container and whole model), and every rejection class with its message.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "maif/nets/model_io.hpp"
#include "maif/nets/safetensors.hpp"
#include "test_files.hpp"
#include "tiny_architecture.hpp"

using maif::test::contains;
using namespace maif::nets;

namespace {

SafetensorsFile sample_file() {
  SafetensorsFile f;
  f.tensors["b"] = Tensor{{2, 3}, {1, 2, 3, 4, 5, 6}};
  f.tensors["a"] = Tensor{{3}, {-1.5f, 0.25f, 3e-38f}};
  f.metadata["architecture"] = "mvae128";
  return f;
}

// Rebuilds a file with a hand-written header over the given buffer.
std::vector<std::byte> with_header(const std::string& header, const std::vector<std::byte>& buffer) {
  std::vector<std::byte> out(8 + header.size());
  const std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::byte>((n >> (8 * i)) & 0xff);
  std::memcpy(out.data() + 8, header.data(), header.size());
  out.insert(out.end(), buffer.begin(), buffer.end());
  return out;
}

std::vector<std::byte> floats(std::initializer_list<float> v) {
  std::vector<std::byte> b(4 * v.size());
  std::memcpy(b.data(), std::data(v), b.size());
  return b;
}

std::string rejection(const std::vector<std::byte>& bytes) {
  try {
    decode_safetensors(bytes, "test.safetensors");
  } catch (const SafetensorsError& e) {
    return e.what();
  }
  return "";
}


}  // namespace

TEST_CASE("safetensors round-trips tensors and metadata bit for bit, deterministically") {
  const SafetensorsFile f = sample_file();
  const std::vector<std::byte> bytes = encode_safetensors(f);
  CHECK((bytes.size() - 8) % 4 == 0);
  const SafetensorsFile g = decode_safetensors(bytes, "x");
  CHECK(g.metadata == f.metadata);
  REQUIRE(g.tensors.size() == 2);
  CHECK(g.tensors.at("a").shape == f.tensors.at("a").shape);
  CHECK(std::memcmp(g.tensors.at("a").values.data(), f.tensors.at("a").values.data(), 12) == 0);
  CHECK(g.tensors.at("b").values == f.tensors.at("b").values);
  CHECK(encode_safetensors(g) == bytes);
  // The layout the format specifies: header length, JSON with offsets relative to the buffer.
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(bytes[i]) << (8 * i);
  const auto header = nlohmann::json::parse(std::string(reinterpret_cast<const char*>(bytes.data()) + 8, n));
  CHECK(header["a"]["dtype"] == "F32");
  CHECK(header["a"]["data_offsets"] == nlohmann::json::array({0, 12}));
  CHECK(header["b"]["data_offsets"] == nlohmann::json::array({12, 36}));
  CHECK(header["__metadata__"]["architecture"] == "mvae128");
}

TEST_CASE("safetensors rejects malformed files with clear errors") {
  const std::vector<std::byte> good = encode_safetensors(sample_file());
  SUBCASE("truncated") {
    CHECK(contains(rejection(std::vector<std::byte>(good.begin(), good.begin() + 5)), "truncated"));
    CHECK(contains(rejection(std::vector<std::byte>(good.begin(), good.begin() + 20)), "truncated"));
    CHECK(contains(rejection(std::vector<std::byte>(good.begin(), good.end() - 4)), "past the buffer"));
  }
  SUBCASE("oversized header length") {
    std::vector<std::byte> b = good;
    b[7] = std::byte{0x7f};
    CHECK(contains(rejection(b), "exceeds the 100 MB limit"));
  }
  SUBCASE("header not JSON / not an object") {
    CHECK(contains(rejection(with_header("{not json", {})), "not valid JSON"));
    CHECK(contains(rejection(with_header("[1, 2]", {})), "not a JSON object"));
  }
  SUBCASE("wrong dtype") {
    const std::string h = R"({"w": {"dtype": "F16", "shape": [2], "data_offsets": [0, 4]}})";
    CHECK(contains(rejection(with_header(h, floats({1}))), "dtype F16"));
  }
  SUBCASE("shape does not match the byte range") {
    const std::string h = R"({"w": {"dtype": "F32", "shape": [3], "data_offsets": [0, 8]}})";
    CHECK(contains(rejection(with_header(h, floats({1, 2}))), "shape holds 3"));
  }
  SUBCASE("header lies about offsets: overlap, gap, past the end, reversed, uncovered bytes") {
    const auto buf = floats({1, 2, 3, 4});
    CHECK(contains(rejection(with_header(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]},
      "b": {"dtype": "F32", "shape": [2], "data_offsets": [4, 12]}})", floats({1, 2, 3}))), "overlaps"));
    CHECK(contains(rejection(with_header(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [4, 12]}})",
                                         floats({1, 2, 3}))), "gap"));
    CHECK(contains(rejection(with_header(R"({"a": {"dtype": "F32", "shape": [4], "data_offsets": [0, 16]}})",
                                         floats({1, 2}))), "past the buffer"));
    CHECK(contains(rejection(with_header(R"({"a": {"dtype": "F32", "shape": [0], "data_offsets": [8, 0]}})", buf)),
                   "begin > end"));
    CHECK(contains(rejection(with_header(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})", buf)),
                   "not covered"));
    CHECK(contains(rejection(with_header(R"({"a": {"dtype": "F32", "shape": [-2], "data_offsets": [0, 8]}})", buf)),
                   "negative"));
  }
  SUBCASE("NaN and Inf weights") {
    const std::string h = R"({"w": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})";
    CHECK(contains(rejection(with_header(h, floats({1, std::numeric_limits<float>::quiet_NaN()}))), "NaN or Inf"));
    CHECK(contains(rejection(with_header(h, floats({std::numeric_limits<float>::infinity(), 0}))), "NaN or Inf"));
  }
  SUBCASE("non-string metadata") {
    CHECK(contains(rejection(with_header(R"({"__metadata__": {"k": 3}})", {})), "not a string"));
  }
}

TEST_CASE("a trained model round-trips through safetensors and is checked against the architecture") {
  const Architecture arch = test::tiny_architecture();
  TrainedModel m{make_mvae<float>(arch, 17), {}, "abc123", {{"epochs", 3}}};
  m.normalisation.q_mean = {0.1f, -0.2f, 0.3f, -0.4f, 0.5f, 0.6f, 1.0f};
  m.normalisation.q_std = {0.7f, 0.5f, 0.3f, 0.2f, 0.5f, 0.3f, 1.0f};
  m.normalisation.image_mean = 0.0917f;
  m.normalisation.image_std = 0.21f;
  m.normalisation.sigma_q = {0.49f, 0.25f, 0.09f, 0.04f, 0.25f, 0.09f, 0.0f};
  m.normalisation.sigma_v.assign(arch.image_size(), 0.0f);
  for (std::size_t p = 0; p < m.normalisation.sigma_v.size(); ++p) m.normalisation.sigma_v[p] = 1e-4f * float(p % 97);
  const SafetensorsFile f = to_safetensors(m);
  const std::vector<std::byte> bytes = encode_safetensors(f);
  const TrainedModel back = model_from_safetensors(decode_safetensors(bytes, "m"), "m", &arch);
  CHECK(encode_safetensors(to_safetensors(back)) == bytes);  // everything, bit for bit
  CHECK(back.normalisation.image_mean == m.normalisation.image_mean);
  CHECK(back.normalisation.q_std == m.normalisation.q_std);
  CHECK(back.dataset_sha256 == "abc123");
  CHECK(back.model.dec_v.layers[1].weight == m.model.dec_v.layers[1].weight);
  CHECK(expected_tensors(arch).size() == 2 * 10 + 2);  // 10 parameterised layers, sigma_q, sigma_v

  auto message = [&](SafetensorsFile broken, const Architecture* a) {
    try {
      model_from_safetensors(broken, "m", a);
    } catch (const SafetensorsError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SafetensorsFile wrong_shape = f;
  wrong_shape.tensors["dec_v.1.weight"].shape = {8, 4, 2, 8};
  CHECK(contains(message(wrong_shape, &arch), "has shape [8, 4, 2, 8], the architecture needs [8, 4, 4, 4]"));
  SafetensorsFile missing = f;
  missing.tensors.erase("dec_q.1.bias");
  CHECK(contains(message(missing, &arch), "missing tensor 'dec_q.1.bias'"));
  SafetensorsFile extra = f;
  extra.tensors["dec_q.9.weight"] = Tensor{{1}, {0}};
  CHECK(contains(message(extra, &arch), "unexpected tensor"));
  SafetensorsFile other = f;
  other.metadata["architecture"] = "resnet";
  CHECK(contains(message(other, nullptr), "unknown architecture 'resnet'"));
  CHECK(contains(message(f, nullptr), "unknown architecture 'tiny32'"));
  const Architecture mvae = mvae128();
  CHECK(contains(message(f, &mvae), "expected 'mvae128'"));
  SafetensorsFile bad_meta = f;
  bad_meta.metadata["q_std"] = "[1, 2]";
  CHECK(contains(message(bad_meta, &arch), "not 7 numbers"));

  // The training camera: written, read back, checked; a file from before the key reads as 1.
  CHECK(f.metadata.at("camera_supersampling") == "1");
  TrainedModel seen_finer = m;
  seen_finer.camera_supersampling = 4;
  CHECK(model_from_safetensors(to_safetensors(seen_finer), "m", &arch).camera_supersampling == 4);
  SafetensorsFile before_the_key = f;
  before_the_key.metadata.erase("camera_supersampling");
  CHECK(model_from_safetensors(before_the_key, "m", &arch).camera_supersampling == 1);
  for (const char* bad : {"0", "9", "4.0", "", "-1", "44"}) {
    SafetensorsFile bad_camera = f;
    bad_camera.metadata["camera_supersampling"] = bad;
    CAPTURE(bad);
    CHECK(contains(message(bad_camera, &arch), "camera_supersampling must be an integer 1..8"));
  }
  seen_finer.camera_supersampling = 0;
  CHECK_THROWS_AS(to_safetensors(seen_finer), SafetensorsError);

  // The training arm's hand: written as on/off, read back; a file from before the key reads as off.
  CHECK(f.metadata.at("hand") == "off");
  TrainedModel with_hand = m;
  with_hand.hand = true;
  CHECK(to_safetensors(with_hand).metadata.at("hand") == "on");
  CHECK(model_from_safetensors(to_safetensors(with_hand), "m", &arch).hand);
  before_the_key.metadata.erase("hand");
  CHECK_FALSE(model_from_safetensors(before_the_key, "m", &arch).hand);
  for (const char* bad : {"yes", "true", "", "On"}) {
    SafetensorsFile bad_hand = f;
    bad_hand.metadata["hand"] = bad;
    CAPTURE(bad);
    CHECK(contains(message(bad_hand, &arch), "hand must be 'on' or 'off'"));
  }
}

TEST_CASE("a checkpoint carries the optimiser state") {
  const Architecture arch = test::tiny_architecture();
  Checkpoint c{TrainedModel{make_mvae<float>(arch, 1), {}, "d", {}}, {}, 4, 0, {}, 0};
  c.trained.normalisation.sigma_v.assign(arch.image_size(), 0.01f);
  c.adam = make_adam_state(c.trained.model);
  c.adam.steps = 123;
  c.adam.m[2][0].weight.setConstant(0.5f);
  const SafetensorsFile f = to_safetensors(c);
  const Checkpoint back = checkpoint_from_safetensors(f, "c", &arch);
  CHECK(back.epochs_done == 4);
  CHECK(back.adam.steps == 123);
  CHECK(back.adam.m[2][0].weight == c.adam.m[2][0].weight);
  CHECK(encode_safetensors(to_safetensors(back)) == encode_safetensors(f));
  // A weights file does not accept optimiser tensors.
  CHECK_THROWS_AS(model_from_safetensors(f, "c", &arch), SafetensorsError);
}

TEST_CASE("fuzz_safetensors regression: a zero-element tensor round-trips (no memcpy from a null pointer)") {
  SafetensorsFile f;
  f.tensors["empty"] = Tensor{{0, 3}, {}};
  f.tensors["x"] = Tensor{{2}, {1.5f, -2.0f}};
  const SafetensorsFile back = decode_safetensors(encode_safetensors(f), "empty");
  CHECK(back.tensors.at("empty").shape == std::vector<std::int64_t>{0, 3});
  CHECK(back.tensors.at("empty").values.empty());
  CHECK(back.tensors.at("x").values == f.tensors.at("x").values);
}
