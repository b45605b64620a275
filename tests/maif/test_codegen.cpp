// maif-codegen as a user runs it: a valid model file gives a header and its source, twice the same bytes, stamped
// with the file's SHA-256; every malformed input class gives exactly one line on stderr starting with
// "maif-codegen:" and a non-zero exit status, and writes neither file.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "maif/nets/model_io.hpp"
#include "maif/nets/sha256.hpp"

namespace {

namespace fs = std::filesystem;
using maif::nets::SafetensorsFile;

const fs::path scratch = fs::path(MAIF_BINARY_DIR) / "test_scratch" / "codegen";
const std::string valid_weights = std::string(MAIF_BINARY_DIR) + "/generated/weights/paper_random.safetensors";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

struct Run {
  int status = 0;
  std::string stderr_text;
};

Run codegen(const std::string& weights, const fs::path& out_dir, const std::string& extra = "") {
  const fs::path err = scratch / "stderr.txt";
  const std::string cmd = std::string("\"") + MAIF_CODEGEN_EXE + "\" --weights \"" + weights + "\" --out \"" +
                          out_dir.string() + "\" " + extra + " 2> \"" + err.string() + "\"";
  Run r;
  r.status = std::system(cmd.c_str());
  r.stderr_text = read_text(err);
  return r;
}

// The valid file's bytes with the JSON header rewritten by `edit` (re-padded, length updated).
std::string with_header(const std::function<void(nlohmann::json&)>& edit) {
  const std::string bytes = read_text(valid_weights);
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  nlohmann::json header = nlohmann::json::parse(bytes.substr(8, n));
  edit(header);
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((text.size() >> (8 * i)) & 0xff);
  return out + text + bytes.substr(8 + n);
}

// The valid file decoded, changed by `edit`, and written again by nets' own writer.
std::string with_content(const std::function<void(SafetensorsFile&)>& edit) {
  SafetensorsFile f = maif::nets::read_safetensors(valid_weights);
  edit(f);
  const std::vector<std::byte> bytes = maif::nets::encode_safetensors(f);
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

void check_rejected(const std::string& what, const std::string& bytes, const std::string& expect_in_message) {
  CAPTURE(what);
  const fs::path file = scratch / (what + ".safetensors");
  const fs::path out = scratch / ("out_" + what);
  fs::remove_all(out);
  write_bytes(file, bytes);
  const Run r = codegen(file.string(), out);
  CHECK(r.status != 0);
  CHECK(r.stderr_text.rfind("maif-codegen: ", 0) == 0);
  CHECK(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n') == 1);
  CHECK(r.stderr_text.find(expect_in_message) != std::string::npos);
  CHECK(!fs::exists(out / "paper.hpp"));
  CHECK(!fs::exists(out / "paper.cpp"));
  MESSAGE(what << ": " << r.stderr_text);
}

}  // namespace

TEST_CASE("maif-codegen: the same input gives the same bytes, stamped with the input's SHA-256") {
  fs::create_directories(scratch);
  fs::remove_all(scratch / "a");
  fs::remove_all(scratch / "b");
  REQUIRE(codegen(valid_weights, scratch / "a").status == 0);
  REQUIRE(codegen(valid_weights, scratch / "b").status == 0);
  // Without --name the model struct is named after the architecture.
  for (const char* file : {"paper.hpp", "paper.cpp"}) {
    CAPTURE(file);
    const std::string a = read_text(scratch / "a" / file);
    CHECK(a == read_text(scratch / "b" / file));
    CHECK(a.find(MAIF_BINARY_DIR) == std::string::npos);  // no paths of this build in the output
    CHECK(a.find(MAIF_SOURCE_DIR) == std::string::npos);
  }
  const std::string header = read_text(scratch / "a" / "paper.hpp");
  const std::string source = read_text(scratch / "a" / "paper.cpp");
  CHECK(header.find(maif::nets::sha256_file_hex(valid_weights)) != std::string::npos);
  CHECK(header.find("struct paper {") != std::string::npos);
  // The header declares, the source defines: including the model costs a parse of declarations.
  CHECK(header.size() < 30000);
  CHECK(source.size() > 1000000);
  CHECK(header.find("nets/") == std::string::npos);  // written in the kernel's vocabulary only
  // The build's own files came from the same file and name: byte-identical to a fresh run.
  fs::remove_all(scratch / "named");
  REQUIRE(codegen(valid_weights, scratch / "named", "--name paper_random").status == 0);
  for (const char* file : {"paper_random.hpp", "paper_random.cpp"}) {
    CAPTURE(file);
    CHECK(read_text(scratch / "named" / file) ==
          read_text(fs::path(MAIF_BINARY_DIR) / "generated/paper_random/maif/model" / file));
  }
  CHECK(read_text(scratch / "named" / "paper_random.hpp").find("struct paper_random {") != std::string::npos);
}

TEST_CASE("maif-codegen: every malformed input class is rejected with one line") {
  fs::create_directories(scratch);
  const std::string valid = read_text(valid_weights);
  check_rejected("truncated", valid.substr(0, valid.size() - 100), "truncated");
  check_rejected("header_length_only", valid.substr(0, 5), "truncated");
  check_rejected("wrong_dtype", with_header([](nlohmann::json& h) { h["dec_v.1.weight"]["dtype"] = "F16"; }), "dtype");
  check_rejected("lying_offsets", with_header([](nlohmann::json& h) {
                   auto& o = h["dec_v.1.weight"]["data_offsets"];
                   o = {o[0].get<std::uint64_t>() + 4, o[1].get<std::uint64_t>() + 4};
                 }),
                 "dec_v.1.weight");
  check_rejected("offsets_past_end", with_header([](nlohmann::json& h) {
                   for (auto& [name, entry] : h.items())
                     if (name != "__metadata__" && entry["data_offsets"][1].get<std::uint64_t>() > 1000)
                       entry["data_offsets"][1] = entry["data_offsets"][1].get<std::uint64_t>() + (1u << 30);
                 }),
                 "past the buffer");
  check_rejected("wrong_shape", with_content([](SafetensorsFile& f) {
                   auto& t = f.tensors["dec_v.1.weight"];
                   t.shape = {t.shape[1], t.shape[0], t.shape[2], t.shape[3]};
                 }),
                 "shape");
  check_rejected("nan_weight", with_content([](SafetensorsFile& f) { f.tensors["dec_q.0.weight"].values[17] = std::nanf(""); }),
                 "NaN");
  check_rejected("inf_sigma_v", with_content([](SafetensorsFile& f) { f.tensors["sigma_v"].values[3] = INFINITY; }),
                 "NaN or Inf");
  check_rejected("missing_tensor", with_content([](SafetensorsFile& f) { f.tensors.erase("dec_v.2.bias"); }),
                 "missing tensor 'dec_v.2.bias'");
  check_rejected("unexpected_tensor", with_content([](SafetensorsFile& f) { f.tensors["dec_v.9.weight"] = {{1}, {0.5f}}; }),
                 "unexpected tensor");
  check_rejected("unknown_architecture", with_content([](SafetensorsFile& f) { f.metadata["architecture"] = "mvae256"; }),
                 "unknown architecture");
  check_rejected("missing_metadata", with_content([](SafetensorsFile& f) { f.metadata.erase("q_std"); }), "q_std");
  check_rejected("not_json", std::string("\x08\0\0\0\0\0\0\0{{{{{{{{", 16), "JSON");
}

TEST_CASE("maif-codegen: a missing file and a bad --name are one-line errors") {
  fs::create_directories(scratch);
  Run r = codegen((scratch / "does_not_exist.safetensors").string(), scratch / "none");
  CHECK(r.status != 0);
  CHECK(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n') == 1);
  r = codegen(valid_weights, scratch / "badname", "--name 9lives");
  CHECK(r.status != 0);
  CHECK(r.stderr_text.find("not a C++ identifier") != std::string::npos);
}

TEST_CASE("maif-codegen --quantize int16,int8: one header with both integer forms, the int8 one derived") {
  fs::create_directories(scratch);
  const std::string fixture = std::string(MAIF_SOURCE_DIR) + "/data/golden/fixture32.safetensors";
  for (const char* dir : {"both_a", "both_b"}) {
    fs::remove_all(scratch / dir);
    REQUIRE(codegen(fixture, scratch / dir, "--quantize int16,int8").status == 0);
  }
  const std::string header = read_text(scratch / "both_a" / "fixture32.hpp");
  CHECK(header == read_text(scratch / "both_b" / "fixture32.hpp"));
  CHECK(read_text(scratch / "both_a" / "fixture32.cpp") == read_text(scratch / "both_b" / "fixture32.cpp"));
  CHECK(header.find("struct fixture32 {") != std::string::npos);
  CHECK(header.find("struct fixture32_q8 : fixture32 {") != std::string::npos);
  CHECK(header.find("static const std::int8_t qweight") != std::string::npos);
  CHECK(header.find("static const std::int16_t qweight") != std::string::npos);
  // The derived struct redeclares integer members only: the float arrays appear once per layer.
  CHECK(header.find("struct dec_v_0 : fixture32::dec_v_0 {") != std::string::npos);

  Run r = codegen(fixture, scratch / "twice", "--quantize int8,int8");
  CHECK(r.status != 0);
  CHECK(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n') == 1);
  CHECK(r.stderr_text.find("twice") != std::string::npos);
  CHECK_FALSE(fs::exists(scratch / "twice" / "fixture32.hpp"));
  r = codegen(fixture, scratch / "int4", "--quantize int4");
  CHECK(r.status != 0);
  CHECK(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n') == 1);
  CHECK_FALSE(fs::exists(scratch / "int4" / "fixture32.hpp"));
}

TEST_CASE("maif-codegen --fc-int16-rows: rows for the FC layers that large, the same bytes twice; bad values refused") {
  fs::create_directories(scratch);
  const std::string fixture = std::string(MAIF_SOURCE_DIR) + "/data/golden/fixture32.safetensors";
  for (const char* dir : {"rows_a", "rows_b"}) {
    fs::remove_all(scratch / dir);
    REQUIRE(codegen(fixture, scratch / dir, "--fc-int16-rows 1024").status == 0);
  }
  const std::string header = read_text(scratch / "rows_a" / "fixture32.hpp");
  CHECK(header == read_text(scratch / "rows_b" / "fixture32.hpp"));
  CHECK(read_text(scratch / "rows_a" / "fixture32.cpp") == read_text(scratch / "rows_b" / "fixture32.cpp"));
  // fixture32's FC 64 -> 512 (32,768 weights) and its joint decoder's FC 64 -> 32 (2,048) get rows; the
  // last joint layer (32 -> 7, 224 weights) does not, nor does any encoder layer.
  std::size_t rows = 0;
  const std::string declaration = "static const std::int16_t row_weights[";
  for (std::size_t at = header.find(declaration); at != std::string::npos; at = header.find(declaration, at + 1)) ++rows;
  CHECK(rows == 2);
  CHECK(header.find(declaration + "32768]") != std::string::npos);
  CHECK(header.find(declaration + "2048]") != std::string::npos);
  // Off by default.
  fs::remove_all(scratch / "rows_off");
  REQUIRE(codegen(fixture, scratch / "rows_off").status == 0);
  CHECK(read_text(scratch / "rows_off" / "fixture32.hpp").find("row_weights") == std::string::npos);
  for (const char* bad : {"-1", "many", "1.5"}) {
    CAPTURE(bad);
    fs::remove_all(scratch / "rows_bad");
    const Run r = codegen(fixture, scratch / "rows_bad", std::string("--fc-int16-rows ") + bad);
    CHECK(r.status != 0);
    CHECK(r.stderr_text.rfind("maif-codegen: ", 0) == 0);
    CHECK(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n') == 1);
    CHECK(r.stderr_text.find("--fc-int16-rows") != std::string::npos);
    CHECK_FALSE(fs::exists(scratch / "rows_bad" / "fixture32.hpp"));
  }
}
