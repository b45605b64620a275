// camera_bench --json OUT [--frames N] [--cpu C]
//
// Frame time of the OSMesa camera at 64, 128 and 256 px: render() (draw the Panda with its hand posed by
// FK and wait for llvmpipe to finish), read() into uint8 and into float, and the paper's pixel noise
// (variance 0.25) on a float frame. Poses cycle through 200 seeded draws from the motor-babbling ranges,
// computed before timing. Each call is timed on its own with steady_clock; percentiles are
// nearest-rank-like (LatencyStats). The process is pinned to one CPU (llvmpipe's rasteriser threads,
// created with the first context, inherit the pinning); LP_NUM_THREADS=0 makes llvmpipe rasterise in the
// calling thread. On a shared machine the wall-clock tail is other processes' time slices (~4 ms each,
// visible in the pure-arithmetic noise stage too), so render is also timed in process CPU time
// (CLOCK_PROCESS_CPUTIME_ID: all threads, llvmpipe's included), which preemption does not inflate.
// Prints a table and writes JSON; never fails on timing.
#include <sched.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "latency_stats.hpp"
#include "maif/plant/arm_description.hpp"
#include "maif/plant/camera.hpp"
#include "maif/plant/rigid_body_model.hpp"
#include "maif/plant/visual_disturbance.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

double process_cpu_ms() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return 1e3 * double(now.tv_sec) + 1e-6 * double(now.tv_nsec);
}

std::vector<std::vector<Eigen::Isometry3d>> babbling_trajectory(const maif::plant::ArmDescription& arm, int count) {
  const double lower[7] = {-1.2, -1.0, -0.5, -1.0, -1.0, 0.0, 1.0}, upper[7] = {1.2, 1.0, 0.5, -0.05, 1.0, 1.0, 1.0};
  const maif::plant::RigidBodyModel model(arm);
  std::mt19937_64 engine(2021);
  std::vector<std::vector<Eigen::Isometry3d>> poses;
  for (int n = 0; n < count; ++n) {
    Eigen::VectorXd q(7);
    for (int j = 0; j < 7; ++j) q[j] = lower[j] + (upper[j] - lower[j]) * (double(engine() >> 11) * 0x1p-53);
    poses.emplace_back(arm.links.size());
    model.link_poses(q, poses.back());
  }
  return poses;
}

struct SizeResult {
  int size = 0;
  maif::bench::LatencyStats render, render_cpu, read_u8, read_f32, noise;
};

SizeResult measure(const maif::plant::ArmDescription& arm, int size, int frames,
                   const std::vector<std::vector<Eigen::Isometry3d>>& trajectory) {
  maif::plant::CameraConfig config;
  config.placement.width = config.placement.height = size;
  maif::plant::Camera camera(arm, config);
  maif::plant::VisualDisturbanceConfig noise_config;
  noise_config.noise_variance = 0.25;
  maif::plant::VisualDisturbance noise(noise_config);
  std::vector<std::uint8_t> gray8(camera.pixel_count());
  std::vector<float> gray(camera.pixel_count()), noisy(camera.pixel_count());
  for (int warm_up = 0; warm_up < 20; ++warm_up) camera.render(trajectory[static_cast<std::size_t>(warm_up)]);

  std::vector<double> render_ms, render_cpu_ms, read_u8_ms, read_f32_ms, noise_ms;
  for (auto* v : {&render_ms, &render_cpu_ms, &read_u8_ms, &read_f32_ms, &noise_ms})
    v->reserve(static_cast<std::size_t>(frames));
  for (int frame = 0; frame < frames; ++frame) {
    const double cpu0 = process_cpu_ms();
    const auto t0 = Clock::now();
    camera.render(trajectory[static_cast<std::size_t>(frame) % trajectory.size()]);
    const auto t1 = Clock::now();
    const double cpu1 = process_cpu_ms();
    camera.read(gray8);
    const auto t2 = Clock::now();
    camera.read(gray);
    const auto t3 = Clock::now();
    noisy = gray;
    const auto t4 = Clock::now();
    noise.apply(noisy);
    const auto t5 = Clock::now();
    render_ms.push_back(elapsed_ms(t0, t1));
    render_cpu_ms.push_back(cpu1 - cpu0);
    read_u8_ms.push_back(elapsed_ms(t1, t2));
    read_f32_ms.push_back(elapsed_ms(t2, t3));
    noise_ms.push_back(elapsed_ms(t4, t5));
  }
  return {size, maif::bench::LatencyStats::of(render_ms), maif::bench::LatencyStats::of(render_cpu_ms),
          maif::bench::LatencyStats::of(read_u8_ms),
          maif::bench::LatencyStats::of(read_f32_ms), maif::bench::LatencyStats::of(noise_ms)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Frame time of the OSMesa camera at 64/128/256 px"};
  std::string json_path;
  int frames = 2000;
  int cpu = -2;
  app.add_option("--json", json_path, "write the results here")->required();
  app.add_option("--frames", frames, "timed frames per size")->check(CLI::PositiveNumber);
  app.add_option("--cpu", cpu, "pin to this CPU (default: the one we start on; -1: do not pin)");
  CLI11_PARSE(app, argc, argv);

  if (!maif::bench::pin_to_cpu(cpu, "camera_bench")) return 1;
  const char* lp_threads = std::getenv("LP_NUM_THREADS");
  const std::string lp_num_threads = lp_threads ? lp_threads : "unset (llvmpipe: one per CPU)";

  try {
    maif::plant::ArmLoadOptions options;
    options.with_hand = true;
    const auto arm = maif::plant::load_shipped_arm(options);
    const auto trajectory = babbling_trajectory(arm, 200);
    std::vector<SizeResult> results;
    for (const int size : {64, 128, 256}) results.push_back(measure(arm, size, frames, trajectory));

    std::printf("camera_bench: %d frames per size, CPU %d, LP_NUM_THREADS %s, times in ms\n", frames, cpu,
                lp_num_threads.c_str());
    std::printf("%-6s %-14s %9s %9s %9s %9s %9s\n", "size", "stage", "p50", "p99", "p99.9", "max", "mean");
    nlohmann::ordered_json sizes = nlohmann::ordered_json::array();
    for (const SizeResult& r : results) {
      const std::pair<const char*, const maif::bench::LatencyStats*> stages[] = {
          {"render", &r.render},     {"render_cpu", &r.render_cpu}, {"read_u8", &r.read_u8},
          {"read_f32", &r.read_f32}, {"noise_0.25", &r.noise}};
      nlohmann::ordered_json entry{{"size", r.size}};
      for (const auto& [name, stats] : stages) {
        std::printf("%-6d %-14s %9.4f %9.4f %9.4f %9.4f %9.4f\n", r.size, name, stats->p50, stats->p99, stats->p999,
                    stats->max, stats->mean);
        entry[std::string(name) + "_ms"] = stats->to_json();
      }
      sizes.push_back(entry);
    }
    const nlohmann::ordered_json out{{"benchmark", "camera_bench"},
                                     {"frames_per_size", frames},
                                     {"cpu", cpu},
                                     {"lp_num_threads", lp_num_threads},
                                     {"arm", "panda with hand, " + std::to_string(arm.links.size()) + " links"},
                                     {"targets_128px_ms", {{"p50", 0.5}, {"p99", 2.0}}},
                                     {"sizes", sizes}};
    if (!maif::bench::write_json(json_path, out, "camera_bench")) return 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "camera_bench: %s\n", error.what());
    return 1;
  }
  return 0;
}
