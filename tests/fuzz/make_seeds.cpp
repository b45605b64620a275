// maif-fuzz-seeds OUT_DIR: writes the fuzz targets' seed corpora, OUT_DIR/<target>/<name>, byte for byte
// the same on every run (fixed seeds, the project's own writers). tests/fuzz/corpus is its output;
// the test fuzz_corpus_is_current regenerates it and compares.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_architecture.hpp"
#include "fuzz_inputs.hpp"
#include "maif/atomic_file.hpp"
#include "maif/nets/dataset.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/npy.hpp"
#include "maif/nets/safetensors.hpp"
#include "maif/nets/toy_arm.hpp"

namespace fs = std::filesystem;
using namespace maif::nets;

namespace {

std::vector<std::byte> bytes_of(const std::string& s) {
  const auto* p = reinterpret_cast<const std::byte*>(s.data());
  return std::vector<std::byte>(p, p + s.size());
}

std::vector<std::byte> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw std::runtime_error("cannot read " + p.string());
  return bytes_of(s);
}

void put(const fs::path& dir, const std::string& name, const std::vector<std::byte>& bytes) {
  fs::create_directories(dir);
  maif::write_file_atomically(dir / name, bytes, maif::FileSync::rename_only);
}

std::vector<std::byte> with_prefix(std::uint8_t first, const std::string& text) {
  std::vector<std::byte> out{static_cast<std::byte>(first)};
  const auto rest = bytes_of(text);
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

void safetensors_seeds(const fs::path& dir) {
  static constexpr Architecture arch = maif::fuzz::fuzz_architecture();
  Dataset data = make_toy_arm_dataset(6, arch.image_height, arch.image_width, 11);
  Checkpoint c{TrainedModel{make_mvae<float>(arch, 3), compute_normalisation(data, {0, 1, 2, 3, 4, 5}),
                            std::string(64, 'a'), {{"seed", 3}}},
               {}, 2, 0, {}, 0};
  c.adam = make_adam_state(c.trained.model);
  c.adam.steps = 12;
  put(dir, "model", encode_safetensors(to_safetensors(c.trained)));
  put(dir, "checkpoint", encode_safetensors(to_safetensors(c)));
  SafetensorsFile small;
  small.tensors["a"] = Tensor{{2, 3}, {1, 2, 3, 4, 5, 6}};
  small.tensors["b"] = Tensor{{0}, {}};
  small.tensors["c"] = Tensor{{}, {0.5f}};
  small.metadata["key"] = "value";
  put(dir, "tensors", encode_safetensors(small));
  put(dir, "empty", encode_safetensors(SafetensorsFile{}));
}

void npy_seeds(const fs::path& dir) {
  const float f[14] = {0, 1, -1, 0.5f, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  const std::uint8_t u[24] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 255};
  put(dir, "f4_2x7", encode_npy(NpyType::float32, {2, 7}, f, sizeof f));
  put(dir, "u1_2x3x4", encode_npy(NpyType::uint8, {2, 3, 4}, u, sizeof u));
  put(dir, "f4_1d", encode_npy(NpyType::float32, {3}, f, 12));
  put(dir, "f4_scalar", encode_npy(NpyType::float32, {}, f, 4));
  // Format version 2.0 (4-byte header length), as numpy writes for very long headers.
  const std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }";
  std::string v2 = std::string("\x93NUMPY\x02\x00", 8);
  const std::string padded = header + std::string((64 - (12 + header.size() + 1) % 64) % 64, ' ') + "\n";
  for (int k = 0; k < 4; ++k) v2 += static_cast<char>((padded.size() >> (8 * k)) & 0xff);
  v2 += padded;
  v2.append(reinterpret_cast<const char*>(f), 8);
  put(dir, "f4_v2", bytes_of(v2));
}

void dataset_seeds(const fs::path& dir, const fs::path& scratch) {
  Dataset d = make_toy_arm_dataset(3, 8, 8, 5);
  d.meta["seed"] = 5;
  const fs::path ds = scratch / "dataset.scratch";
  fs::remove_all(ds);
  write_dataset(ds.string(), d);
  const std::vector<std::vector<std::byte>> files = {read_file(ds / "meta.json"), read_file(ds / "q.npy"),
                                                     read_file(ds / "qdot.npy"), read_file(ds / "images.npy")};
  put(dir, "toy_3x8x8", maif::fuzz::join_parts(0, files));
  put(dir, "toy_3x8x8_rehash", maif::fuzz::join_parts(1, files));
  fs::remove_all(ds);
}

void urdf_seeds(const fs::path& dir, const fs::path& source_dir) {
  const auto panda = read_file(source_dir / "data" / "panda.urdf");
  const std::string panda_text(reinterpret_cast<const char*>(panda.data()), panda.size());
  put(dir, "panda", with_prefix(0, panda_text));
  put(dir, "panda_hand", with_prefix(2, panda_text));
  const std::string link = R"(<link name="L"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1.5"/>)"
                           R"(<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>)"
                           R"(<visual><geometry><cylinder radius="0.05" length="0.2"/></geometry>)"
                           R"(<material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>)"
                           R"(<collision><geometry><sphere radius="0.06"/></geometry></collision></link>)";
  auto named = [&](const std::string& name) {
    std::string l = link;
    l.replace(l.find("\"L\""), 3, "\"" + name + "\"");
    return l;
  };
  const std::string joint = R"(<joint name="J" type="revolute"><parent link="P"/><child link="C"/>)"
                            R"(<origin xyz="0 0 0.2" rpy="0 0.5 0"/><axis xyz="0 0 1"/>)"
                            R"(<limit lower="-1.5" upper="1.5" effort="20" velocity="2"/>)"
                            R"(<dynamics damping="0.1" friction="0.2"/></joint>)";
  auto joined = [&](const std::string& name, const std::string& parent, const std::string& child) {
    std::string j = joint;
    j.replace(j.find("\"J\""), 3, "\"" + name + "\"");
    j.replace(j.find("\"P\""), 3, "\"" + parent + "\"");
    j.replace(j.find("\"C\""), 3, "\"" + child + "\"");
    return j;
  };
  const std::string two = "<robot name=\"two\">" + named("base") + named("a") + named("b") +
                          joined("j1", "base", "a") + joined("j2", "a", "b") + "</robot>";
  put(dir, "two_joints", with_prefix(1, two));
  const std::string flange = "<robot name=\"flange\">" + named("base") + named("a") + named("link8") +
                             joined("j1", "base", "a") +
                             R"(<joint name="f" type="fixed"><parent link="a"/><child link="link8"/>)"
                             R"(<origin xyz="0 0 0.1" rpy="0 0 0"/></joint></robot>)";
  put(dir, "flange_hand", with_prefix(2, flange));
}

void cli_seeds(const fs::path& dir) {
  // Byte 0 selects the parser (see fuzz_cli.cpp): 0 mod 3 parse_vector, 1 mod 3 parse_per_joint, 2 on/off.
  put(dir, "vector_any", with_prefix(0, "0.1,-0.2,3e-3"));
  put(dir, "vector_7", with_prefix(24, "0,0.5,0,-2,0,2.5,0"));
  put(dir, "per_joint_broadcast", with_prefix(19, "0.25"));
  put(dir, "per_joint_7", with_prefix(19, "1, 2, 3, 4, 5, 6, 7"));
  put(dir, "on", with_prefix(2, "on"));
  put(dir, "off", with_prefix(2, "off"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: maif-fuzz-seeds OUT_DIR SOURCE_DIR\n");
    return 2;
  }
  try {
    const fs::path out = argv[1], source = argv[2];
    for (const char* target : {"safetensors", "npy", "dataset", "urdf", "cli"}) fs::remove_all(out / target);
    safetensors_seeds(out / "safetensors");
    npy_seeds(out / "npy");
    dataset_seeds(out / "dataset", out);
    urdf_seeds(out / "urdf", source);
    cli_seeds(out / "cli");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif-fuzz-seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
