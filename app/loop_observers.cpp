#include "loop_observers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "maif/plant/gray_png.hpp"

namespace maif::app {
namespace fs = std::filesystem;

namespace {
void write_vector(std::FILE* f, const Eigen::VectorXd& v) {
  for (int i = 0; i < v.size(); ++i) std::fprintf(f, ",%.9g", v(i));
}
}  // namespace

TraceWriter::TraceWriter(const fs::path& path, int n, bool belief, bool image_error, bool imagined)
    : file_(std::fopen(path.c_str(), "w")), path_(path), belief_(belief), image_error_(image_error),
      imagined_(imagined) {
  if (!file_) throw std::runtime_error("cannot write '" + path.string() + "'");
  std::FILE* f = file_.get();
  std::fprintf(f, "t");
  if (imagined) {
    for (const char* name : {"mu", "qd"})
      for (int i = 1; i <= n; ++i) std::fprintf(f, ",%s%d", name, i);
    std::fprintf(f, ",img_goal_err,ee_err\n");
    return;
  }
  for (const char* name : {"q", "qdot", "q_meas", "tau", "qd"})
    for (int i = 1; i <= n; ++i) std::fprintf(f, ",%s%d", name, i);
  if (belief) {
    for (int i = 1; i <= n; ++i) std::fprintf(f, ",mu%d", i);
    std::fprintf(f, ",F");
  }
  if (image_error) std::fprintf(f, ",img_err");
  std::fprintf(f, ",ee_x,ee_y,ee_z,ee_err\n");
}

void TraceWriter::step(const LoopStep& s) {
  std::FILE* f = file_.get();
  std::fprintf(f, "%.6f", s.t_s);
  if (imagined_) {
    write_vector(f, *s.q);
    write_vector(f, *s.goal);
    std::fprintf(f, ",%.9g,%.9g\n", s.goal_image_error, s.ee_error_m);
    return;
  }
  const auto& st = s.plant->state();
  for (const Eigen::VectorXd* v : {&st.q, &st.qdot, &s.plant->sensors().q, &st.tau_command, s.goal}) write_vector(f, *v);
  if (belief_) {
    write_vector(f, s.belief->mu);
    std::fprintf(f, ",%.9g", s.belief->free_energy);
  }
  if (image_error_) std::fprintf(f, ",%.9g", s.belief->image_error);
  std::fprintf(f, ",%.9g,%.9g,%.9g,%.9g\n", s.flange.x(), s.flange.y(), s.flange.z(), s.ee_error_m);
}

void TraceWriter::finish() {
  if (std::fflush(file_.get()) != 0) throw std::runtime_error("cannot write " + path_.filename().string());
}

void ReachRecorder::episode_start(const Episode& e) {
  q0_ = e.q0;
  samples_.clear();
  outcome_ = {};
  have_motor_prev_ = false;
  const auto expected = static_cast<std::size_t>(std::max(0.0, e.duration_s) * 1000.0) + 1;
  samples_.reserve(expected);
  outcome_.ee_error.reserve(expected);
}

void ReachRecorder::step(const LoopStep& s) {
  ++outcome_.steps;
  if (s.non_finite) ++outcome_.nan_steps;
  if (s.fault) ++outcome_.faults;
  if (s.plant) {  // how far the robot moved (in an imagined run it stays at q0)
    const plant::PlantState& st = s.plant->state();
    outcome_.max_drift = std::max(outcome_.max_drift, (st.q - q0_).cwiseAbs().maxCoeff());
    outcome_.max_motor_tau = std::max(outcome_.max_motor_tau, st.tau_motor.cwiseAbs().maxCoeff());
    if (have_motor_prev_ && st.time_s > motor_prev_t_)
      outcome_.max_motor_dtau = std::max(outcome_.max_motor_dtau, (st.tau_motor - motor_prev_).cwiseAbs().maxCoeff() /
                                                                      (st.time_s - motor_prev_t_));
    motor_prev_ = st.tau_motor;
    motor_prev_t_ = st.time_s;
    have_motor_prev_ = true;
    outcome_.limits = st;
  }
  outcome_.ee_error.push_back(s.ee_error_m);
  samples_.push_back(ReachSample{s.t_s, *s.q, *s.goal, s.belief ? s.belief->mu : Eigen::VectorXd(), s.flange,
                                 s.goal_flange, *s.tau});
}

void ReachRecorder::episode_end(const std::vector<double>& goal_starts) {
  outcome_.metrics = compute_reach_metrics(samples_, goal_starts);
}

FrameSaver::FrameSaver(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create '" + dir_.string() + "': " + ec.message());
}

void FrameSaver::frame(const plant::CameraFeed& feed, const BeliefView* belief) {
  gray_.resize(feed.camera().pixel_count());
  feed.latest_gray8(gray_);
  char name[64];
  std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(feed.frame_index()));
  plant::write_gray_png((dir_ / name).string(), feed.camera().width(), feed.camera().height(), gray_);
  // The controller's prediction g_v(z) at the same instant (its last step), clipped to [0, 1] for the
  // 8-bit file: the decoder's linear output may stray slightly outside. Copied here, when a frame is
  // due, never per step.
  if (!belief || belief->predicted_image.size() != gray_.size()) return;
  const auto predicted = belief->predicted_image;
  for (std::size_t i = 0; i < gray_.size(); ++i)
    gray_[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(static_cast<double>(predicted[i]), 0.0, 1.0)));
  std::snprintf(name, sizeof name, "predicted_%06lld.png", static_cast<long long>(feed.frame_index()));
  plant::write_gray_png((dir_ / name).string(), feed.camera().width(), feed.camera().height(), gray_);
}

void FrameSaver::goal(int index, const Eigen::VectorXd&, const plant::Camera* camera) {
  if (!camera) return;
  gray_.resize(camera->pixel_count());
  camera->read(std::span<std::uint8_t>(gray_));
  plant::write_gray_png((dir_ / ("goal_" + std::to_string(index) + ".png")).string(), camera->width(),
                        camera->height(), gray_);
}

}  // namespace maif::app
