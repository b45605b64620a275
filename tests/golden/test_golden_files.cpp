// The golden-trace reader never passes a damaged or foreign file: truncated anywhere, another format
// version, another model's hash, a flipped bit in an input, an output or the CRC, trailing bytes, an
// empty or a missing file each give a one-line reason (and `maif-golden check` exits 1). Recording
// is reproducible byte for byte. The same for the fixed-point MAIF's trace (golden_maif_fixed.hpp).
#include <doctest/doctest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "scratch_dir.hpp"
#include "golden_check.hpp"
#include "golden_maif_fixed.hpp"
#include "golden_maif_fixed_record.hpp"
#include "golden_record.hpp"
#include "maif/model/fixture32.h"

namespace {

const std::string golden_dir = std::string(MAIF_SOURCE_DIR) + "/data/golden";

std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string write_bytes(const std::string& name, const std::vector<unsigned char>& bytes) {
  const std::string path = (maif::test::scratch_dir("maif_golden_test_" + name)).string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                               static_cast<std::streamsize>(bytes.size()));
  return path;
}

maif::golden::CheckResult check(const std::string& path) {
  static std::vector<unsigned char> arena(16u << 20);
  const maif_model* models[] = {&maif_model_fixture32};
  return maif::golden::check_file(path.c_str(), models, 1, arena.data(), arena.size());
}

// Refused, with one line that contains `reason`.
void require_refused(const std::string& path, const char* reason) {
  const maif::golden::CheckResult r = check(path);
  CHECK_FALSE(r.ok);
  CHECK(std::strchr(r.message, '\n') == nullptr);
  CHECK(std::strlen(r.message) > 0);
  INFO(r.message);
  CHECK(std::strstr(r.message, reason) != nullptr);
}

void put_word(std::vector<unsigned char>& b, std::size_t word, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[4 * word + i] = static_cast<unsigned char>(v >> (8 * i));
}

}  // namespace

TEST_CASE("golden: the committed PAIF, BPC and fixture32 MAIF traces replay bit for bit") {
  for (const char* name : {"paif", "bpc", "maif_fixture32"}) {
    const maif::golden::CheckResult r = check(golden_dir + "/" + name + ".golden");
    INFO(r.message);
    CHECK(r.ok);
    CHECK(r.steps > 0);
  }
}

TEST_CASE("golden: truncated, foreign, corrupt and missing files are refused with one line") {
  const std::vector<unsigned char> good = read_bytes(golden_dir + "/maif_fixture32.golden");
  REQUIRE(good.size() > 1000);
  REQUIRE(check(write_bytes("good", good)).ok);

  // Truncated: inside the magic, the header, the parameters, the first frame, a step, before the CRC.
  for (std::size_t keep : {std::size_t(0), std::size_t(3), std::size_t(40), std::size_t(150), std::size_t(2000),
                           good.size() / 2, good.size() - 5, good.size() - 1}) {
    CAPTURE(keep);
    std::vector<unsigned char> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(keep));
    require_refused(write_bytes("cut", cut), keep < 8 ? "truncated" : "truncated");
  }
  std::vector<unsigned char> other_version = good;
  put_word(other_version, 2, 2);
  require_refused(write_bytes("version", other_version), "format version 2");

  std::vector<unsigned char> other_model = good;
  other_model[4 * 4 + 7] ^= 0x01;  // one hex digit of the model hash
  require_refused(write_bytes("model", other_model), "model sha256");

  // The MAIF header's warm-up count (word 22, after the magic, version, kind, hash, steps and image
  // size) beyond max_warm_up: refused before any replay (fuzz_golden found a header asking for
  // 0x0d000000 iterations, which replayed for hours).
  REQUIRE(good[4 * 22] == 20);  // the standard fixture32 trace warms up 20 iterations
  std::vector<unsigned char> long_warm_up = good;
  put_word(long_warm_up, 22, 0x0d000000u);
  require_refused(write_bytes("warm_up", long_warm_up), "warm-up of 218103808 iterations, more than 10000");

  // A model hash with a byte that is not a hex digit (fuzz_golden: a newline there reached the
  // one-line message): refused as such.
  std::vector<unsigned char> bad_hash = good;
  bad_hash[4 * 4 + 10] = '\n';
  require_refused(write_bytes("hash_bytes", bad_hash), "not 64 lower-case hex digits");

  std::vector<unsigned char> not_golden = good;
  not_golden[0] = 'X';
  require_refused(write_bytes("magic", not_golden), "no MAIFGOLD magic");

  // A flipped bit in the last step's recorded torque: the replay disagrees there.
  std::vector<unsigned char> output_bit = good;
  const std::size_t last_step_outputs_words = 7 + 1 + 1 + 7 + 7 + 1 + 1 + 1;
  output_bit[good.size() - 8 - 4 * last_step_outputs_words] ^= 0x01;
  require_refused(write_bytes("output", output_bit), "step 399: torque[0]");

  // A flipped bit in an input (the first sensor value of the first step): caught by the outputs or
  // the CRC, never a pass.
  std::vector<unsigned char> input_bit = good;
  input_bit[good.size() / 2] ^= 0x40;
  CHECK_FALSE(check(write_bytes("input", input_bit)).ok);

  std::vector<unsigned char> crc = good;
  crc.back() ^= 0x80;
  require_refused(write_bytes("crc", crc), "CRC-32 mismatch");

  std::vector<unsigned char> trailing = good;
  trailing.push_back(0);
  require_refused(write_bytes("trailing", trailing), "bytes after the trailer");

  require_refused(write_bytes("empty", {}), "truncated");
  require_refused("/nonexistent/maif.golden", "cannot open");
}

TEST_CASE("golden: maif-golden check exits 1 on a bad file and 0 on good ones") {
  const std::vector<unsigned char> good = read_bytes(golden_dir + "/paif.golden");
  std::vector<unsigned char> cut(good.begin(), good.begin() + 1000);
  const std::string bad = write_bytes("cli_cut", cut);
  auto status = [](const std::string& args) {
    const int s = std::system((std::string(MAIF_GOLDEN_EXE) + " " + args + " 2>/dev/null >/dev/null").c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  };
  CHECK(status("check " + golden_dir + "/paif.golden " + golden_dir + "/bpc.golden") == 0);
  CHECK(status("check " + bad) == 1);
  CHECK(status("check " + golden_dir + "/paif.golden " + bad) == 1);
  CHECK(status("record nosuch --out /tmp/x") == 2);
  CHECK(status("frobnicate") == 2);
}

TEST_CASE("golden: recording is reproducible byte for byte and a recorded file checks") {
  maif::golden::RecordOptions o;
  REQUIRE(maif::golden::standard_options("maif_fixture32", o));
  o.model = &maif_model_fixture32;
  o.steps = 60;
  const std::string a = write_bytes("rec_a", {}), b = write_bytes("rec_b", {});
  REQUIRE(maif::golden::record_file(a, o).empty());
  REQUIRE(maif::golden::record_file(b, o).empty());
  CHECK(read_bytes(a) == read_bytes(b));
  CHECK(check(a).ok);
  CHECK_FALSE(std::filesystem::exists(a + ".partial"));
}

TEST_CASE("golden: the fixed-point MAIF trace replays bit for bit, re-records to the same bytes, refuses damage") {
  const std::string committed = golden_dir + "/maif_q16.golden";
  const maif::golden::CheckResult r = maif::golden::check_maif_q16_file(committed.c_str());
  INFO(r.message);
  REQUIRE(r.ok);
  CHECK(r.steps == 400);
  CHECK(std::strstr(r.message, "189 visual steps") != nullptr);  // the image path is in the trace

  // The recorder (the standard options) writes the committed bytes.
  maif::golden::RecordOptions o;
  REQUIRE(maif::golden::standard_options("maif_q16", o));
  const std::string again = write_bytes("q16_again", {});
  REQUIRE(maif::golden::record_maif_q16_file(again, o).empty());
  const std::vector<unsigned char> good = read_bytes(committed);
  CHECK(read_bytes(again) == good);

  auto refused = [](const std::string& path, const char* reason) {
    const maif::golden::CheckResult bad = maif::golden::check_maif_q16_file(path.c_str());
    CHECK_FALSE(bad.ok);
    CHECK(std::strchr(bad.message, '\n') == nullptr);
    INFO(bad.message);
    CHECK(std::strstr(bad.message, reason) != nullptr);
  };
  // The last step's recorded torque[0] (outputs: torque 7, fault, F, mu 7, mu' 7, two errors, visual).
  std::vector<unsigned char> output_bit = good;
  const std::size_t last_step_outputs_words = 7 + 1 + 1 + 7 + 7 + 1 + 1 + 1;
  output_bit[good.size() - 8 - 4 * last_step_outputs_words] ^= 0x01;
  refused(write_bytes("q16_output", output_bit), "step 399: the replayed outputs differ");
  std::vector<unsigned char> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
  refused(write_bytes("q16_cut", cut), "truncated");
  std::vector<unsigned char> other_model = good;
  other_model[4 * 4 + 7] ^= 0x01;
  refused(write_bytes("q16_model", other_model), "another model");
  std::vector<unsigned char> long_warm_up = good;
  put_word(long_warm_up, 22, 0x0d000000u);
  refused(write_bytes("q16_warm_up", long_warm_up), "warm-up iterations asked for");
  std::vector<unsigned char> crc = good;
  crc.back() ^= 0x80;
  refused(write_bytes("q16_crc", crc), "CRC-32 mismatch");
  // The float reader points to the fixed-point one instead of replaying it.
  const maif::golden::CheckResult by_float_reader = check(committed);
  CHECK_FALSE(by_float_reader.ok);
  CHECK(std::strstr(by_float_reader.message, "check_maif_q16_file") != nullptr);
}
