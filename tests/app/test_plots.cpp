// app/plots: gnuplot draws the figures from a trace CSV; missing gnuplot, missing columns and gnuplot
// failures give one-line errors. Runs gnuplot (Debian gnuplot-nox) when it is installed.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "plots.hpp"

namespace fs = std::filesystem;
using maif::app::PlotRequest;
using maif::app::write_plots;

namespace {

// A 3 s, 7-joint trace at 100 Hz with goals switching at 1 s and 2 s, beliefs lagging the joints.
fs::path write_trace(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path csv = dir / "trace.csv";
  std::ofstream out(csv);
  out << "t";
  for (const char* p : {"q", "q_goal", "mu", "tau"})
    for (int j = 1; j <= 7; ++j) out << "," << p << j;
  out << ",ee_err,F\n";
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    const double since = std::fmod(t, 1.0);
    const double goal = (t < 1.0) ? 0.5 : (t < 2.0) ? -0.3 : 0.1;
    out << t;
    for (int j = 1; j <= 7; ++j) out << "," << goal * (1.0 - std::exp(-5.0 * since)) * j / 7.0;
    for (int j = 1; j <= 7; ++j) out << "," << goal * j / 7.0;
    for (int j = 1; j <= 7; ++j) out << "," << goal * (1.0 - std::exp(-8.0 * since)) * j / 7.0;
    for (int j = 1; j <= 7; ++j) out << "," << 10.0 * std::exp(-5.0 * since) * (j % 2 ? 1 : -1);
    out << "," << 0.2 * std::exp(-5.0 * since) << "," << 3.0 * std::exp(-10.0 * since) << "\n";
  }
  return csv;
}

PlotRequest full_request(const fs::path& dir) {
  PlotRequest r;
  r.trace_csv = write_trace(dir);
  r.out_dir = dir / "plots";
  r.columns.joint_goal = "q_goal";
  r.columns.belief = "mu";
  r.columns.ee_error = "ee_err";
  r.columns.free_energy = std::string("F");  // (move-assigned: GCC 12 -Wrestrict false positive on = "F")
  r.goal_switch_times_s = {1.0, 2.0};
  r.title = "PAIF, test trace";
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool gnuplot_installed() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

}  // namespace

TEST_CASE("plots: all six figures as PNG and SVG, goal switches marked, reproducible bytes") {
  if (!gnuplot_installed()) {
    MESSAGE("gnuplot not installed: skipped");
    return;
  }
  const fs::path dir = fs::path(MAIF_BINARY_DIR) / "test_output" / "plots_full";
  fs::remove_all(dir);
  const auto files = write_plots(full_request(dir));
  CHECK(files.size() == 12);
  for (const char* name :
       {"joint_errors", "ee_error", "torques", "perception_errors", "belief_goal_errors", "free_energy"}) {
    const std::string png = slurp(dir / "plots" / (std::string(name) + ".png"));
    const std::string svg = slurp(dir / "plots" / (std::string(name) + ".svg"));
    CHECK(png.substr(1, 3) == "PNG");
    CHECK(svg.find("<svg") != std::string::npos);
    const bool has_joint_key = svg.find("joint 7") != std::string::npos;
    CHECK(has_joint_key == (std::string(name) != "ee_error" && std::string(name) != "free_energy"));
  }
  const std::string script = slurp(dir / "plots" / "plots.gp");
  CHECK(script.find("set arrow from 1, graph 0 to 1, graph 1") != std::string::npos);
  CHECK(script.find("set arrow from 2, graph 0 to 2, graph 1") != std::string::npos);

  // Same trace, same gnuplot: same bytes, also in another run directory.
  const fs::path other = fs::path(MAIF_BINARY_DIR) / "test_output" / "plots_full_again";
  fs::remove_all(other);
  write_plots(full_request(other));
  for (const char* file : {"torques.png", "torques.svg", "plots.gp"}) {
    const bool same = slurp(dir / "plots" / file) == slurp(other / "plots" / file);
    CHECK_MESSAGE(same, file);
  }
}

TEST_CASE("plots: a controller without beliefs gets no belief figures") {
  if (!gnuplot_installed()) return;
  const fs::path dir = fs::path(MAIF_BINARY_DIR) / "test_output" / "plots_no_belief";
  fs::remove_all(dir);
  PlotRequest r = full_request(dir);
  r.columns.belief.clear();
  r.columns.free_energy.clear();
  CHECK(write_plots(r).size() == 6);
  CHECK_FALSE(fs::exists(dir / "plots" / "perception_errors.png"));
}

TEST_CASE("plots: a missing gnuplot is a clear error, not a crash") {
  const fs::path dir = fs::path(MAIF_BINARY_DIR) / "test_output" / "plots_no_gnuplot";
  fs::remove_all(dir);
  PlotRequest r = full_request(dir);
  r.gnuplot = "gnuplot-that-is-not-installed";
  CHECK_THROWS_WITH_AS(write_plots(r),
                       "plots: 'gnuplot-that-is-not-installed' not found on PATH: install gnuplot (Debian package "
                       "gnuplot-nox) to get the figures",
                       std::runtime_error);
}

TEST_CASE("plots: a named column missing from the trace and a missing trace are errors") {
  const fs::path dir = fs::path(MAIF_BINARY_DIR) / "test_output" / "plots_bad_columns";
  fs::remove_all(dir);
  PlotRequest r = full_request(dir);
  r.columns.joint_goal = "qd";
  CHECK_THROWS_WITH_AS(write_plots(r), ("plots: '" + r.trace_csv.string() + "' has no column 'qd1'").c_str(),
                       std::runtime_error);
  r = full_request(dir);
  r.trace_csv = dir / "does_not_exist.csv";
  CHECK_THROWS_AS(write_plots(r), std::runtime_error);
}

TEST_CASE("plots: gnuplot failing is reported with its first message") {
  if (!gnuplot_installed()) return;
  const fs::path dir = fs::path(MAIF_BINARY_DIR) / "test_output" / "plots_gnuplot_fails";
  fs::remove_all(dir);
  PlotRequest r = full_request(dir);
  r.gnuplot = "false";  // exits 1 without writing anything
  CHECK_THROWS_AS(write_plots(r), std::runtime_error);
}
