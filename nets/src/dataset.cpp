#include "maif/nets/dataset.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>

#include "maif/atomic_file.hpp"
#include "maif/nets/npy.hpp"
#include "maif/nets/sha256.hpp"

namespace maif::nets {
namespace {

std::vector<std::byte> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DatasetError("dataset: cannot open " + path);
  in.seekg(0, std::ios::end);
  std::vector<std::byte> bytes(static_cast<std::size_t>(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw DatasetError("dataset: error reading " + path);
  return bytes;
}

void write_bytes(const std::string& path, std::span<const std::byte> bytes) {
  try {
    write_file_atomically(path, bytes);
  } catch (const FileWriteError& e) {
    throw DatasetError(std::string("dataset: ") + e.what());
  }
}

}  // namespace

void write_dataset(const std::string& dir, Dataset& d) {
  const std::size_t n = d.size();
  if (d.q.size() != 7 * n || d.qdot.size() != 7 * n || d.height <= 0 || d.width <= 0 ||
      d.images.size() != n * d.image_size())
    throw DatasetError("dataset: inconsistent in-memory sizes (q " + std::to_string(d.q.size()) + ", qdot " +
                       std::to_string(d.qdot.size()) + ", images " + std::to_string(d.images.size()) + ")");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw DatasetError("dataset: cannot create " + dir + ": " + ec.message());
  const auto N = static_cast<std::int64_t>(n);
  const auto q = encode_npy(NpyType::float32, {N, 7}, d.q.data(), d.q.size() * 4);
  const auto qdot = encode_npy(NpyType::float32, {N, 7}, d.qdot.data(), d.qdot.size() * 4);
  const auto images = encode_npy(NpyType::uint8, {N, d.height, d.width}, d.images.data(), d.images.size());
  Sha256 h;
  h.update(q);
  h.update(qdot);
  h.update(images);
  d.sha256 = h.finish_hex();
  // meta.json goes first and comes back last: a dataset rewritten in place and killed half-way has no
  // meta.json (or, if the kill hit between the renames, a checksum that no longer matches), so it
  // never reads as valid.
  std::filesystem::remove(dir + "/meta.json", ec);
  if (ec) throw DatasetError("dataset: cannot remove the old " + dir + "/meta.json: " + ec.message());
  write_bytes(dir + "/q.npy", q);
  write_bytes(dir + "/qdot.npy", qdot);
  write_bytes(dir + "/images.npy", images);
  d.meta["format"] = dataset_format;
  d.meta["samples"] = n;
  d.meta["image_height"] = d.height;
  d.meta["image_width"] = d.width;
  d.meta["sha256"] = d.sha256;
  const std::string meta = d.meta.dump(2) + '\n';
  write_bytes(dir + "/meta.json", std::as_bytes(std::span<const char>(meta.data(), meta.size())));
}

Dataset read_dataset(const std::string& dir) {
  const std::string meta_path = dir + "/meta.json";
  std::ifstream meta_in(meta_path);
  if (!meta_in) throw DatasetError("dataset: cannot open " + meta_path);
  const std::string meta_text((std::istreambuf_iterator<char>(meta_in)), std::istreambuf_iterator<char>());
  if (meta_in.bad()) throw DatasetError("dataset: error reading " + meta_path);
  return decode_dataset(meta_text, read_bytes(dir + "/q.npy"), read_bytes(dir + "/qdot.npy"),
                        read_bytes(dir + "/images.npy"), dir);
}

Dataset decode_dataset(const std::string& meta_text, const std::vector<std::byte>& q_bytes,
                       const std::vector<std::byte>& qdot_bytes, const std::vector<std::byte>& image_bytes,
                       const std::string& dir) {
  const std::string meta_path = dir + "/meta.json";
  Dataset d;
  try {
    d.meta = nlohmann::json::parse(meta_text);
  } catch (const nlohmann::json::exception& e) {
    throw DatasetError("dataset: " + meta_path + " is not valid JSON: " + e.what());
  }
  std::int64_t samples = 0;
  try {
    if (d.meta.at("format").get<std::string>() != dataset_format)
      throw DatasetError("dataset: " + meta_path + " has format '" + d.meta.at("format").get<std::string>() +
                         "', expected '" + dataset_format + "'");
    samples = d.meta.at("samples").get<std::int64_t>();
    d.height = d.meta.at("image_height").get<int>();
    d.width = d.meta.at("image_width").get<int>();
    d.sha256 = d.meta.at("sha256").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw DatasetError("dataset: " + meta_path + " lacks a required field: " + e.what());
  }
  if (samples <= 0 || d.height <= 0 || d.width <= 0)
    throw DatasetError("dataset: " + meta_path + " has non-positive samples or image size");

  NpyHeader q, qdot, images;  // parsed in place: the 800 MB of a 50k-sample image array is not copied twice
  try {
    q = parse_npy(q_bytes, dir + "/q.npy");
    qdot = parse_npy(qdot_bytes, dir + "/qdot.npy");
    images = parse_npy(image_bytes, dir + "/images.npy");
  } catch (const NpyError& e) {
    throw DatasetError(std::string("dataset: ") + e.what());
  }
  auto expect = [&](const NpyHeader& a, NpyType type, const std::vector<std::int64_t>& shape, const char* name) {
    auto str = [](const std::vector<std::int64_t>& s) {
      std::string r = "(";
      for (std::size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
      return r + ")";
    };
    if (a.type != type)
      throw DatasetError(std::string("dataset: ") + name + " has the wrong dtype (need " +
                         (type == NpyType::float32 ? "float32" : "uint8") + ")");
    if (a.shape != shape)
      throw DatasetError(std::string("dataset: ") + name + " has shape " + str(a.shape) + ", meta.json says " +
                         str(shape));
  };
  expect(q, NpyType::float32, {samples, 7}, "q.npy");
  expect(qdot, NpyType::float32, {samples, 7}, "qdot.npy");
  expect(images, NpyType::uint8, {samples, d.height, d.width}, "images.npy");

  Sha256 h;
  h.update(q_bytes);
  h.update(qdot_bytes);
  h.update(image_bytes);
  const std::string actual = h.finish_hex();
  if (actual != d.sha256)
    throw DatasetError("dataset: checksum mismatch in " + dir + ": meta.json says " + d.sha256 + ", files hash to " +
                       actual);

  const auto n = static_cast<std::size_t>(samples);
  d.q.resize(7 * n);
  std::memcpy(d.q.data(), q_bytes.data() + q.data_offset, 4 * d.q.size());
  d.qdot.resize(7 * n);
  std::memcpy(d.qdot.data(), qdot_bytes.data() + qdot.data_offset, 4 * d.qdot.size());
  d.images.resize(n * d.image_size());
  std::memcpy(d.images.data(), image_bytes.data() + images.data_offset, d.images.size());
  for (float v : d.q)
    if (!std::isfinite(v)) throw DatasetError("dataset: q.npy contains NaN or Inf");
  for (float v : d.qdot)
    if (!std::isfinite(v)) throw DatasetError("dataset: qdot.npy contains NaN or Inf");
  return d;
}

int camera_supersampling(const Dataset& d) {
  const auto camera = d.meta.find("camera");
  if (camera == d.meta.end() || !camera->is_object() || !camera->contains("supersampling")) return 1;
  const nlohmann::json& s = (*camera)["supersampling"];
  if (!s.is_number_integer() || s.get<std::int64_t>() < 1 || s.get<std::int64_t>() > 8)
    throw DatasetError("dataset: meta.json camera.supersampling must be an integer 1..8, got " + s.dump());
  return s.get<int>();
}

bool hand_attached(const Dataset& d) {
  const auto hand = d.meta.find("hand");
  if (hand == d.meta.end()) return false;
  if (!hand->is_boolean()) throw DatasetError("dataset: meta.json hand must be true or false, got " + hand->dump());
  return hand->get<bool>();
}

}  // namespace maif::nets
