#include "babbling.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "closed_loop.hpp"
#include "baseline_controllers.hpp"
#include "maif/plant/camera.hpp"
#include "maif/plant/gaussian_noise.hpp"
#include "maif/plant/plant.hpp"

namespace maif::app {
namespace {

// Fills rows [first, last) of the dataset: every sample_steps-th plant period, (q, qdot) and the
// camera's image of the arm at that instant.
class DatasetRecorder final : public LoopObserver {
 public:
  DatasetRecorder(nets::Dataset& out, plant::Camera& camera, std::size_t first, long sample_steps,
                  std::atomic<std::size_t>& done)
      : out_(out), camera_(camera), row_(first), sample_steps_(sample_steps), done_(done) {}
  void step(const LoopStep& s) override {
    if (++k_ % sample_steps_ != 0) return;
    const auto& st = s.plant->state();
    if (!st.q.allFinite()) throw std::runtime_error("babbling: the simulation diverged");
    for (int i = 0; i < 7; ++i) {
      out_.q[row_ * 7 + i] = static_cast<float>(st.q(i));
      out_.qdot[row_ * 7 + i] = static_cast<float>(st.qdot(i));
    }
    camera_.render(s.plant->link_poses());
    camera_.read(std::span<std::uint8_t>(out_.images.data() + row_ * out_.image_size(), out_.image_size()));
    ++row_;
    done_.fetch_add(1, std::memory_order_relaxed);
  }

 private:
  nets::Dataset& out_;
  plant::Camera& camera_;
  std::size_t row_;
  long sample_steps_, k_ = 0;
  std::atomic<std::size_t>& done_;
};

// One chunk: from home, a new uniform goal in the box every goal_time, the closed loop run until the
// chunk's rows are filled.
void run_chunk(const BabblingConfig& cfg, int chunk, plant::Plant& p, plant::Camera& camera,
               LoopController& controller, nets::Dataset& out, std::atomic<std::size_t>& done) {
  const std::size_t first = static_cast<std::size_t>(chunk) * cfg.chunk_samples;
  const std::size_t last = std::min<std::size_t>(first + cfg.chunk_samples, cfg.samples);
  // splitmix-style mixing inside GaussianNoise makes (seed, chunk) streams independent.
  plant::GaussianNoise rng(cfg.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(chunk) + 1);
  const double dt = p.config().control_period_s;
  const long goal_steps = std::max(1L, std::lround(cfg.goal_time_s / dt));
  const long sample_steps = std::max(1L, std::lround(cfg.sample_interval_s / dt));
  const long steps = static_cast<long>(last - first) * sample_steps;
  Episode episode{home_pose(), {}, static_cast<double>(steps) * dt};
  for (long k = 0; k < steps; k += goal_steps) {
    double u[7];
    for (double& x : u) x = rng.uniform01();
    episode.goals.push_back(GoalSegment{static_cast<double>(k) * dt, cfg.box.sample(u)});
  }
  ClosedLoop loop(p, controller, LoopOptions{});
  DatasetRecorder recorder(out, camera, first, sample_steps, done);
  loop.add(recorder);
  loop.run(episode);
}

}  // namespace

nets::Dataset babble(const plant::ArmDescription& arm, const BabblingConfig& cfg,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
  if (cfg.samples < 1) throw std::invalid_argument("--samples must be >= 1");
  if (cfg.image_size < 16 || cfg.image_size > 1024) throw std::invalid_argument("--size must be in [16, 1024]");
  if (cfg.threads < 1) throw std::invalid_argument("--threads must be >= 1");
  if (!(cfg.goal_time_s > 0) || !(cfg.sample_interval_s > 0))
    throw std::invalid_argument("--goal-time and --interval must be > 0");
  if (arm.dof() != 7) throw std::invalid_argument("babbling drives a 7-joint arm");
  if (cfg.controller != "bpc" && cfg.controller != "paif")
    throw std::invalid_argument("--controller: babbling needs a controller that reaches goals (bpc or paif)");

  nets::Dataset d;
  d.height = d.width = cfg.image_size;
  d.q.assign(static_cast<std::size_t>(cfg.samples) * 7, 0.0f);
  d.qdot.assign(d.q.size(), 0.0f);
  d.images.assign(static_cast<std::size_t>(cfg.samples) * d.image_size(), 0);

  const int chunks = (cfg.samples + cfg.chunk_samples - 1) / cfg.chunk_samples;
  std::atomic<int> next_chunk{0};
  std::atomic<std::size_t> done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    try {
      plant::PlantConfig pc;  // Earth, the robot's gravity compensation on, default joint physics
      plant::Plant p(arm, pc);
      plant::CameraConfig cc;
      cc.placement.width = cc.placement.height = cfg.image_size;
      cc.supersampling = cfg.supersampling;
      plant::Camera camera(arm, cc);
      auto controller = make_baseline_controller(cfg.controller, arm, ControllerOptions{});
      for (int c = next_chunk++; c < chunks; c = next_chunk++) run_chunk(cfg, c, p, camera, *controller, d, done);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next_chunk = chunks;  // stop the others
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min(cfg.threads, chunks); ++t) pool.emplace_back(worker);
  while (done.load() < static_cast<std::size_t>(cfg.samples)) {
    {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (failure) break;
    }
    progress(done.load(), static_cast<std::size_t>(cfg.samples));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  progress(done.load(), static_cast<std::size_t>(cfg.samples));

  nlohmann::json lower = std::vector<double>(cfg.box.lower.data(), cfg.box.lower.data() + 7);
  nlohmann::json upper = std::vector<double>(cfg.box.upper.data(), cfg.box.upper.data() + 7);
  d.meta["producer"] = "maif babble";
  d.meta["seed"] = cfg.seed;
  d.meta["joint_ranges"] = {{"name", cfg.box.name}, {"lower", lower}, {"upper", upper}};
  d.meta["controller"] = cfg.controller;
  d.meta["goal_time_s"] = cfg.goal_time_s;
  d.meta["sample_interval_s"] = cfg.sample_interval_s;
  d.meta["chunk_samples"] = cfg.chunk_samples;
  d.meta["camera"] = {{"width", cfg.image_size},
                      {"height", cfg.image_size},
                      {"supersampling", cfg.supersampling},
                      {"model", "plant::CameraConfig defaults"}};
  d.meta["urdf"] = arm.source_path;
  d.meta["hand"] = arm.hand_attached;
  return d;
}

}  // namespace maif::app
