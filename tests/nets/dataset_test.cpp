// Dataset files: SHA-256 against FIPS vectors, .npy layout, round trip, and every rejection class.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "maif/nets/dataset.hpp"
#include "maif/nets/npy.hpp"
#include "maif/nets/sha256.hpp"
#include "maif/nets/toy_arm.hpp"
#include "test_files.hpp"

using namespace maif::nets;
namespace fs = std::filesystem;

namespace {

std::string sha(const std::string& s) {
  return sha256_hex(std::span<const std::byte>(reinterpret_cast<const std::byte*>(s.data()), s.size()));
}

std::string dataset_error(const fs::path& dir) {
  try {
    read_dataset(dir.string());
  } catch (const DatasetError& e) {
    return e.what();
  }
  return "";
}


void dump(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }

}  // namespace

TEST_CASE("SHA-256 matches the FIPS 180-4 test vectors") {
  CHECK(sha("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  Sha256 h;  // a million 'a's, fed in uneven pieces to exercise the buffering
  const std::string piece(997, 'a');
  std::size_t left = 1'000'000;
  while (left) {
    const std::size_t n = std::min(left, piece.size());
    h.update(piece.data(), n);
    left -= n;
  }
  CHECK(h.finish_hex() == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // fuzz_dataset regression: an empty vector (data() == nullptr) reached memcpy (UBSan: null argument).
  Sha256 e;
  e.update(std::vector<std::byte>{});
  CHECK(e.finish_hex() == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_CASE(".npy files have numpy's layout") {
  const float v[6] = {1, 2, 3, 4, 5, 6};
  const auto bytes = encode_npy(NpyType::float32, {3, 2}, v, sizeof v);
  const std::string head(reinterpret_cast<const char*>(bytes.data()), 10 + 118);
  CHECK(head.substr(1, 5) == "NUMPY");
  CHECK((bytes.size() - sizeof v) % 64 == 0);  // data starts 64-byte aligned
  CHECK(maif::test::contains(head, "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }"));
  const NpyArray a = decode_npy(bytes, "x");
  CHECK(a.shape == std::vector<std::int64_t>{3, 2});
  CHECK(std::memcmp(a.data.data(), v, sizeof v) == 0);
  const auto one = encode_npy(NpyType::uint8, {4}, "abcd", 4);
  CHECK(maif::test::contains(std::string(reinterpret_cast<const char*>(one.data()), one.size()), "'shape': (4,), }"));
}

TEST_CASE("dataset round-trips and its checksum is that of the three array files") {
  Dataset d = make_toy_arm_dataset(20, 16, 12, 3);
  d.meta["seed"] = 3;
  d.meta["camera"] = {{"fov_deg", 60}};
  const fs::path dir = maif::test::fresh_build_scratch("dataset_roundtrip");
  write_dataset(dir.string(), d);
  const Dataset back = read_dataset(dir.string());
  CHECK(back.size() == 20);
  CHECK(back.height == 16);
  CHECK(back.width == 12);
  CHECK(back.q == d.q);
  CHECK(back.qdot == d.qdot);
  CHECK(back.images == d.images);
  CHECK(back.meta["camera"]["fov_deg"] == 60);
  CHECK(back.sha256 == sha(maif::test::read_bytes(dir / "q.npy") + maif::test::read_bytes(dir / "qdot.npy") + maif::test::read_bytes(dir / "images.npy")));
  // Writing the same data again gives the same bytes.
  const fs::path again = maif::test::fresh_build_scratch("dataset_roundtrip_again");
  Dataset d2 = make_toy_arm_dataset(20, 16, 12, 3);
  d2.meta["seed"] = 3;
  d2.meta["camera"] = {{"fov_deg", 60}};
  write_dataset(again.string(), d2);
  for (const char* f : {"q.npy", "qdot.npy", "images.npy", "meta.json"}) CHECK(maif::test::read_bytes(dir / f) == maif::test::read_bytes(again / f));
}

TEST_CASE("corrupt datasets are rejected with clear errors") {
  Dataset d = make_toy_arm_dataset(10, 8, 8, 4);
  const fs::path dir = maif::test::fresh_build_scratch("dataset_corrupt");
  write_dataset(dir.string(), d);
  const std::string q = maif::test::read_bytes(dir / "q.npy"), images = maif::test::read_bytes(dir / "images.npy"), meta = maif::test::read_bytes(dir / "meta.json");
  auto restore = [&] {
    dump(dir / "q.npy", q);
    dump(dir / "images.npy", images);
    dump(dir / "meta.json", meta);
  };
  CHECK(dataset_error(dir).empty());

  dump(dir / "q.npy", "\x93NUMPZ" + q.substr(6));
  CHECK(maif::test::contains(dataset_error(dir), "bad magic"));
  restore();
  dump(dir / "q.npy", q.substr(0, q.size() - 4));
  CHECK(maif::test::contains(dataset_error(dir), "truncated"));
  restore();
  std::string f8 = q;
  f8.replace(f8.find("<f4"), 3, "<f8");
  dump(dir / "q.npy", f8);
  CHECK(maif::test::contains(dataset_error(dir), "unsupported npy dtype '<f8'"));
  restore();
  std::string fortran = q;
  fortran.replace(fortran.find("False"), 5, "True ");
  dump(dir / "q.npy", fortran);
  CHECK(maif::test::contains(dataset_error(dir), "Fortran"));
  restore();
  std::string garbled = q;
  garbled.replace(garbled.find("'shape': ("), 10, "'shape': [");
  dump(dir / "q.npy", garbled);
  CHECK(maif::test::contains(dataset_error(dir), "malformed npy shape"));
  restore();
  // Wrong shape: images of another size, re-encoded consistently.
  const auto other = encode_npy(NpyType::uint8, {10, 8, 9}, std::string(720, 'x').data(), 720);
  dump(dir / "images.npy", std::string(reinterpret_cast<const char*>(other.data()), other.size()));
  CHECK(maif::test::contains(dataset_error(dir), "images.npy has shape (10, 8, 9), meta.json says (10, 8, 8)"));
  restore();
  std::string count = meta;
  count.replace(count.find("\"samples\": 10"), 13, "\"samples\": 11");
  dump(dir / "meta.json", count);
  CHECK(maif::test::contains(dataset_error(dir), "q.npy has shape (10, 7), meta.json says (11, 7)"));
  restore();
  std::string flipped = images;
  flipped.back() = static_cast<char>(flipped.back() ^ 1);
  dump(dir / "images.npy", flipped);
  CHECK(maif::test::contains(dataset_error(dir), "checksum mismatch"));
  restore();
  dump(dir / "meta.json", "{\"format\": \"maif-babble-1\"");
  CHECK(maif::test::contains(dataset_error(dir), "not valid JSON"));
  dump(dir / "meta.json", "{\"format\": \"maif-babble-1\"}");
  CHECK(maif::test::contains(dataset_error(dir), "lacks a required field"));
  restore();
  // A NaN joint angle, with the checksum updated so that only the value is wrong.
  Dataset bad = read_dataset(dir.string());
  bad.q[3] = std::numeric_limits<float>::quiet_NaN();
  const fs::path nan_dir = maif::test::fresh_build_scratch("dataset_nan");
  write_dataset(nan_dir.string(), bad);
  CHECK(maif::test::contains(dataset_error(nan_dir), "q.npy contains NaN or Inf"));
  fs::remove(dir / "qdot.npy");
  CHECK(maif::test::contains(dataset_error(dir), "cannot open"));
}

TEST_CASE("fuzz_npy regressions: a shape whose element count wraps around 2**64 is rejected") {
  // (2**32, 2**32) float32 elements multiplied to 0 in size_t and passed as an empty array.
  const std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }";
  std::string text = std::string("\x93NUMPY\x01\x00", 8);
  text += static_cast<char>(header.size() + 1);
  text += '\0';
  text += header + "\n";
  const auto* p = reinterpret_cast<const std::byte*>(text.data());
  const std::vector<std::byte> file(p, p + text.size());
  CHECK_THROWS_WITH_AS(decode_npy(file, "wrap.npy"), doctest::Contains("more elements than the file"), NpyError);
  // A zero dimension still makes an empty array, whatever the other dimensions are.
  const std::string empty_header = "{'descr': '<f4', 'fortran_order': False, 'shape': (999999999999999, 0), }";
  std::string empty = std::string("\x93NUMPY\x01\x00", 8);
  empty += static_cast<char>(empty_header.size() + 1);
  empty += '\0';
  empty += empty_header + "\n";
  const auto* q = reinterpret_cast<const std::byte*>(empty.data());
  CHECK(decode_npy(std::vector<std::byte>(q, q + empty.size()), "empty.npy").data.empty());
}
