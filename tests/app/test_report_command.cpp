// `maif report` end to end: --quick writes a report with its claims table, shards merged give the same
// bytes as one run, a killed run resumes without recomputing finished jobs, bad input is a one-line
// error, and the HTML renders in headless Chromium (not blank, claims table present).
#include <doctest/doctest.h>
#include <png.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scratch_dir.hpp"
#include "run_maif.hpp"

using maif::test::run_maif;
using maif::test::slurp;
namespace fs = std::filesystem;

namespace {

fs::path temp(const std::string& name) {
  // Under a per-process directory (two CI runs may overlap on one machine); the name keeps its
  // extension (chromium writes a screenshot only to a .png name).
  const fs::path root = maif::test::scratch_dir("maif_report_test");
  fs::create_directories(root);
  const fs::path p = root / name;
  fs::remove_all(p);
  return p;
}

// The one --quick run the test cases share (run once, on first use).
const fs::path& quick_dir() {
  static const fs::path dir = [] {
    const fs::path d = temp("quick");
    const auto start = std::chrono::steady_clock::now();
    const auto r = run_maif("report --quick --jobs 2 --no-progress --out " + d.string());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    MESSAGE("maif report --quick --jobs 2: " << s << " s wall");
    CAPTURE(r.err);
    REQUIRE(r.exit_code == 0);
    return d;
  }();
  return dir;
}

// Every file below `dir` (relative path -> bytes), run_log.json (wall times) left out.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "run_log.json") continue;
    out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  }
  return out;
}

void check_one_line_error(const maif::test::RunResult& r, const std::string& needle) {
  CAPTURE(r.err);
  CHECK(r.exit_code != 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(needle) != std::string::npos);
}

}  // namespace

TEST_CASE("bad input: one line and a non-zero exit") {
  const fs::path d = temp("bad");
  check_one_line_error(run_maif("report --quick --shard 2/2 --out " + d.string()), "--shard");
  check_one_line_error(run_maif("report --quick --shard 1-2 --out " + d.string()), "--shard");
  check_one_line_error(run_maif("report --quick --only sequence,marsgravity --out " + d.string()),
                       "unknown experiment 'marsgravity'");
  check_one_line_error(run_maif("report --quick --out /dev/null/report"), "--out");
  check_one_line_error(run_maif("report --quick"), "--out");
  check_one_line_error(run_maif("report --quick --jobs 0 --only bias --out " + d.string()), "--jobs");
  fs::create_directories(d / "empty");
  check_one_line_error(run_maif("report merge " + (d / "empty").string()), "no manifest.json");
}

TEST_CASE("--quick: report.md, report.html with the claims table, figures and CSVs") {
  const fs::path& d = quick_dir();
  for (const char* f : {"report.md", "report.html", "manifest.json", "figures/sequence_ee_error.png",
                        "figures/sequence_ee_error.svg", "csv/sequence_ee_error.csv", "figures/random_noise0.5.png",
                        "csv/random_noise0.5.csv", "figures/sequence_maif_strip.png", "csv/sequence_maif.csv",
                        "figures/bias_ee_error.png", "figures/compliance_stiffness_variant_ee_error.png"}) {
    CAPTURE(f);
    CHECK(fs::exists(d / f));
  }
  const std::string html = slurp(d / "report.html");
  CHECK(html.find("<table id=\"claims\">") != std::string::npos);
  CHECK(html.find("src=\"data:image/png;base64,") != std::string::npos);
  CHECK(html.find("src=\"figures/") == std::string::npos);  // self-contained
  // Every claim row carries one of the three verdicts.
  std::size_t rows = 0, pos = 0;
  while ((pos = html.find("<tr class=\"", pos)) != std::string::npos) {
    const std::string cls = html.substr(pos + 11, html.find('"', pos + 11) - pos - 11);
    CHECK((cls == "held" || cls == "not-held" || cls == "not-comparable"));
    ++rows;
    ++pos;
  }
  CHECK(rows >= 18);
  // The RMSE-per-time-step CSV has the spread columns, per controller, at the paper's noise level.
  const std::string csv = slurp(d / "csv" / "random_noise0.5.csv");
  CHECK(csv.rfind("t,maif_rmse,maif_std,maif_p10,maif_p90,maif_occluded_rmse", 0) == 0);
  const auto manifest = nlohmann::json::parse(slurp(d / "manifest.json"));
  CHECK(manifest["shard"] == "0/1");
  CHECK(manifest["report"]["quick"] == true);
}

TEST_CASE("--shard K/N + merge: the same bytes as one run; foreign shards are refused") {
  const fs::path& whole = quick_dir();
  const fs::path s0 = temp("s0"), s1 = temp("s1"), merged = temp("merged");
  for (const auto& [dir, shard] : {std::pair{s0, "0/2"}, std::pair{s1, "1/2"}}) {
    const auto r = run_maif(std::string("report --quick --jobs 2 --no-progress --shard ") + shard + " --out " + dir.string());
    CAPTURE(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(!fs::exists(dir / "report.html"));  // a shard alone writes no report
  }
  check_one_line_error(run_maif("report merge --out " + merged.string() + " " + s0.string()), "1 of 2 shards missing");
  check_one_line_error(run_maif("report merge --out " + merged.string() + " " + s0.string() + " " + s0.string()),
                       "given twice");
  const auto r = run_maif("report merge --out " + merged.string() + " " + s0.string() + " " + s1.string());
  CAPTURE(r.err);
  REQUIRE(r.exit_code == 0);
  const auto a = files_of(whole), b = files_of(merged);
  CHECK(a.size() == b.size());
  std::size_t differing = 0;
  for (const auto& [name, bytes] : a) {
    const auto it = b.find(name);
    if (it == b.end() || it->second != bytes) {
      ++differing;
      MESSAGE("differs: " << name);
    }
  }
  CHECK(differing == 0);

  // Another configuration, another model, another version: refused.
  const fs::path other = temp("other");
  REQUIRE(run_maif("report --quick --only bias --no-progress --shard 1/2 --out " + other.string()).exit_code == 0);
  check_one_line_error(run_maif("report merge --out " + merged.string() + " " + s0.string() + " " + other.string()),
                       "another configuration");
  for (const auto& [field, needle] : {std::pair{"model_sha256", "model"}, std::pair{"report_version", "version"}}) {
    const fs::path forged = temp(std::string("forged_") + field);
    fs::copy(s1, forged, fs::copy_options::recursive);
    auto m = nlohmann::json::parse(slurp(forged / "manifest.json"));
    if (std::string(field) == "model_sha256") m["model_sha256"] = "0123456789abcdef";
    else m["report"]["report_version"] = 999;
    std::ofstream(forged / "manifest.json") << m.dump(2) << "\n";
    check_one_line_error(run_maif("report merge --out " + merged.string() + " " + s0.string() + " " + forged.string()),
                         needle);
  }
}

TEST_CASE("a killed run resumes: finished jobs are kept, nothing is recomputed twice, same bytes") {
  const fs::path& whole = quick_dir();
  const fs::path d = temp("killed");
  const std::string args = "report --quick --only bias,imagine --jobs 2 --no-progress --out " + d.string();
  // SIGKILL to the parent after 4 s, mid-job (a job takes a few seconds here); its workers must die with it.
  std::system(("timeout -s KILL 4 " + std::string(MAIF_EXE) + " " + args + " >/dev/null 2>&1").c_str());
  REQUIRE(fs::exists(d / "manifest.json"));
  std::system("sleep 1");
  CHECK(std::system(("pgrep -f -- '--out " + d.string() + "$' >/dev/null").c_str()) != 0);
  std::size_t finished = 0;
  for (const auto& e : fs::directory_iterator(d / "jobs")) {
    if (e.path().extension() != ".json") continue;  // a killed writer's temporary file has another name
    CHECK(nlohmann::json::accept(slurp(e.path())));
    ++finished;
  }
  check_one_line_error(run_maif(args), "--resume");  // not without --resume
  check_one_line_error(run_maif("report --quick --only bias --resume --no-progress --out " + d.string()),
                       "another configuration");
  const auto r = run_maif(args + " --resume");
  CAPTURE(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("reused " + std::to_string(finished) + " finished") != std::string::npos);
  const auto again = run_maif(args + " --resume");
  REQUIRE(again.exit_code == 0);
  CHECK(again.out.find("ran 0, reused 4 finished") != std::string::npos);  // bias: 3 runs, imagine: 1
  // Each job's result is the one the full run computed, byte for byte.
  std::size_t compared = 0;
  for (const auto& e : fs::directory_iterator(d / "jobs")) {
    if (e.path().extension() != ".json") continue;
    CHECK(slurp(e.path()) == slurp(whole / "jobs" / e.path().filename()));
    ++compared;
  }
  CHECK(compared == 4);
}

namespace {
// The share of pixels darker than near-white, and how many grey levels occur, in a PNG screenshot.
std::pair<double, int> ink(const fs::path& png) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_file(&image, png.c_str()) != 0);
  image.format = PNG_FORMAT_GRAY;
  std::vector<png_byte> pixels(PNG_IMAGE_SIZE(image));
  REQUIRE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr) != 0);
  std::size_t dark = 0;
  std::vector<bool> levels(256, false);
  for (png_byte p : pixels) {
    dark += p < 200;
    levels[p] = true;
  }
  return {static_cast<double>(dark) / static_cast<double>(pixels.size()),
          static_cast<int>(std::count(levels.begin(), levels.end(), true))};
}
}  // namespace

TEST_CASE("report.html in headless Chromium: not blank, the claims table is there") {
  const fs::path& d = quick_dir();
  const fs::path shot = temp("screenshot.png"), dom = temp("dom.html"), profile = temp("chromium_profile");
  // A fresh profile: a shared one can be locked by another chromium.
  const std::string chromium = "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir=" +
                               profile.string() + " --window-size=1200,2400 ";
  const std::string url = "file://" + fs::absolute(d / "report.html").string();
  REQUIRE(std::system((chromium + "--screenshot=" + shot.string() + " " + url + " >/dev/null 2>&1").c_str()) == 0);
  REQUIRE(std::system((chromium + "--dump-dom " + url + " >" + dom.string() + " 2>/dev/null").c_str()) == 0);
  const auto [share, levels] = ink(shot);
  CAPTURE(share);
  CAPTURE(levels);
  CHECK(share > 0.02);   // text, tables and figures, not an empty page
  CHECK(levels > 16);    // figures' grey levels, not a flat fill
  const std::string rendered = slurp(dom);
  CHECK(rendered.find("<table id=\"claims\">") != std::string::npos);
  const bool has_verdict =
      rendered.find("<td>not held</td>") != std::string::npos || rendered.find("<td>held</td>") != std::string::npos;
  CHECK(has_verdict);
}
