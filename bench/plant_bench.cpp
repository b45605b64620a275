// Wall time of one plant control period (1 ms, 4 ODE sub-steps, gravity compensation, friction) and the
// real-time factor, for the arm alone and with the hand. Writes JSON (--json) and prints a table.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "latency_stats.hpp"
#include "maif/plant/plant.hpp"

using namespace maif;

namespace {

bench::LatencyStats time_plant(bool with_hand, int substeps, int periods, double& realtime_factor) {
  const plant::ArmDescription arm = plant::load_shipped_arm({.flange_link = "link8", .with_hand = with_hand});
  plant::PlantConfig cfg;
  cfg.substeps = substeps;
  cfg.sigmoid_friction = true;
  cfg.noise_q_var = Eigen::VectorXd::Constant(7, 1e-6);
  plant::Plant p(arm, cfg);
  Eigen::VectorXd q0(7);
  q0 << 0.0, 0.2, 0.0, -1.0, 0.0, 1.2, 0.9;
  p.reset(q0);
  Eigen::VectorXd tau(7);
  std::vector<double> us;
  us.reserve(periods);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < periods; ++k) {
    const double t = k * 1e-3;
    for (int i = 0; i < 7; ++i) tau(i) = 3.0 * std::sin(2.0 * t + i);  // keeps the arm moving
    const auto a = std::chrono::steady_clock::now();
    p.step(tau);
    const auto b = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  realtime_factor = periods * 1e-3 / wall;
  return bench::LatencyStats::of(us);
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  int periods = 20000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) json_path = argv[++i];
    else if (a == "--periods" && i + 1 < argc) periods = std::stoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: plant_bench [--json OUT] [--periods N]\n");
      return 2;
    }
  }
  nlohmann::ordered_json out;
  out["benchmark"] = "plant_step";
  out["unit"] = "microseconds per 1 ms control period";
  std::printf("%-22s %9s %9s %9s %9s %12s\n", "plant (1 ms period)", "p50 us", "p99 us", "p99.9 us", "max us", "x real time");
  for (bool hand : {false, true}) {
    for (int substeps : {4, 8}) {
      double rtf = 0;
      const auto s = time_plant(hand, substeps, periods, rtf);
      const std::string name = std::string(hand ? "arm+hand" : "arm") + ", " + std::to_string(substeps) + " substeps";
      std::printf("%-22s %9.1f %9.1f %9.1f %9.1f %12.1f\n", name.c_str(), s.p50, s.p99, s.p999, s.max, rtf);
      auto j = s.to_json();
      j["hand"] = hand;
      j["substeps"] = substeps;
      j["realtime_factor"] = rtf;
      out["runs"].push_back(j);
    }
  }
  if (!json_path.empty()) {
    if (!maif::bench::write_json(json_path, out, "plant_bench")) return 1;
  }
  return 0;
}
