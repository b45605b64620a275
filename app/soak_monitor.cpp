#include "soak_monitor.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "maif/atomic_file.hpp"

namespace maif::app {
namespace {
// Nearest-rank percentile of v (sorted in place); 0 for an empty window.
double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}
}  // namespace

long resident_kb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

SoakMonitor::SoakMonitor(double window_s, double period_s, std::string csv_path)
    : period_s_(period_s), csv_path_(std::move(csv_path)) {
  if (!(std::isfinite(window_s) && window_s > 0.0 && std::isfinite(period_s) && period_s > 0.0))
    throw std::invalid_argument("the soak window must be > 0 s");
  steps_per_window_ = std::max(1L, std::lround(window_s / period_s));
}

void SoakMonitor::step(const LoopStep& s) {
  ++current_.steps;
  ++total_steps_;
  if (s.non_finite) ++current_.non_finite_steps;
  if (s.controller_cpu_us >= 0.0) {
    ++current_.controller_calls;
    cpu_us_.push_back(s.controller_cpu_us);
    wall_us_.push_back(s.controller_wall_us);
  }
  if (s.belief) current_.latent_max_abs = std::max(current_.latent_max_abs, s.belief->latent_max_abs);
  if (s.tau) current_.tau_max_abs_nm = std::max(current_.tau_max_abs_nm, s.tau->cwiseAbs().maxCoeff());
  if (current_.steps == steps_per_window_) close_window();
}

void SoakMonitor::finish() {
  if (current_.steps > 0) close_window();
}

void SoakMonitor::close_window() {
  current_.end_s = static_cast<double>(total_steps_) * period_s_;
  current_.cpu_max_us = cpu_us_.empty() ? 0.0 : *std::max_element(cpu_us_.begin(), cpu_us_.end());
  current_.wall_max_us = wall_us_.empty() ? 0.0 : *std::max_element(wall_us_.begin(), wall_us_.end());
  current_.cpu_p50_us = percentile(cpu_us_, 0.50);
  current_.cpu_p99_us = percentile(cpu_us_, 0.99);
  current_.wall_p50_us = percentile(wall_us_, 0.50);
  current_.wall_p99_us = percentile(wall_us_, 0.99);
  current_.rss_kb = resident_kb();
  windows_.push_back(current_);
  current_ = SoakWindow{};
  cpu_us_.clear();
  wall_us_.clear();
  if (!csv_path_.empty()) write_file_atomically(csv_path_, csv());
}

std::string SoakMonitor::csv() const {
  std::string out =
      "end_s,steps,controller_calls,non_finite_steps,cpu_p50_us,cpu_p99_us,cpu_max_us,wall_p50_us,wall_p99_us,"
      "wall_max_us,latent_max_abs,tau_max_abs_nm,rss_kb\n";
  char row[512];
  for (const SoakWindow& w : windows_) {
    std::snprintf(row, sizeof row, "%.3f,%ld,%ld,%ld,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.6g,%.6g,%ld\n", w.end_s, w.steps,
                  w.controller_calls, w.non_finite_steps, w.cpu_p50_us, w.cpu_p99_us, w.cpu_max_us, w.wall_p50_us,
                  w.wall_p99_us, w.wall_max_us, w.latent_max_abs, w.tau_max_abs_nm, w.rss_kb);
    out += row;
  }
  return out;
}

std::string SoakMonitor::summary_json() const {
  nlohmann::ordered_json j;
  j["window_s"] = static_cast<double>(steps_per_window_) * period_s_;
  j["windows"] = windows_.size();
  if (!windows_.empty()) {
    const SoakWindow &first = windows_.front(), &last = windows_.back();
    j["first_cpu_p99_us"] = first.cpu_p99_us;
    j["last_cpu_p99_us"] = last.cpu_p99_us;
    j["first_rss_kb"] = first.rss_kb;
    j["last_rss_kb"] = last.rss_kb;
    double z = 0, tau = 0;
    long nan = 0;
    for (const SoakWindow& w : windows_) {
      z = std::max(z, w.latent_max_abs);
      tau = std::max(tau, w.tau_max_abs_nm);
      nan += w.non_finite_steps;
    }
    j["latent_max_abs"] = z;
    j["tau_max_abs_nm"] = tau;
    j["non_finite_steps"] = nan;
  }
  return j.dump();
}

}  // namespace maif::app
