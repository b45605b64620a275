#include "report_jobs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "closed_loop.hpp"
#include "controllers.hpp"
#include "loop_observers.hpp"
#include "maif_controller.hpp"
#include "maif/plant/arm_description.hpp"
#include "maif/plant/camera_feed.hpp"
#include "maif/plant/plant.hpp"
#include "reach_metrics.hpp"

namespace maif::app {
namespace {

// 6 significant digits: enough for every figure and table, a third of the file size of full doubles.
double rounded(double x) {
  if (!std::isfinite(x)) return x;
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return std::strtod(text, nullptr);
}

std::string gray8_base64(std::span<const float> image) {
  std::vector<unsigned char> bytes(image.size());
  for (std::size_t i = 0; i < image.size(); ++i)
    bytes[i] = static_cast<unsigned char>(std::lround(255.0 * std::clamp(static_cast<double>(image[i]), 0.0, 1.0)));
  return base64_encode(bytes.data(), bytes.size());
}

// The report's curves and image strip, sampled from the loop (see report_jobs.hpp).
class CurveRecorder final : public LoopObserver {
 public:
  CurveRecorder(bool full, bool belief, bool images, bool imagined, double dt)
      : full_(full), belief_(belief), images_(images), imagined_(imagined), dt_(dt),
        every_(std::max(1L, std::lround(kCurveSampleS / dt))) {
    columns_ = {"t", "ee_err"};
    if (!full_) return;
    for (const char* name : {"qerr", "tau"})
      for (int i = 1; i <= 7; ++i) columns_.push_back(name + std::to_string(i));
    if (belief_) {
      for (const char* name : {"bge", "pe"})
        for (int i = 1; i <= 7; ++i) columns_.push_back(name + std::to_string(i));
      columns_.push_back("F");
    }
    if (images_) columns_.push_back("img_err");
  }
  void episode_start(const Episode& e) override {
    ends_.clear();
    for (std::size_t i = 1; i < e.goals.size(); ++i) ends_.push_back(e.goals[i].start_s);
    ends_.push_back(e.duration_s);
    count_ = 0;
  }
  void frame(const plant::CameraFeed& feed, const BeliefView*) override {
    if (!full_ || !images_) return;
    camera_.assign(feed.image().begin(), feed.image().end());
    width_ = feed.camera().width();
    height_ = feed.camera().height();
  }
  void step(const LoopStep& s) override {
    ++count_;
    if (count_ % every_ == 0) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      row.push_back(rounded(s.t_s));
      row.push_back(rounded(s.ee_error_m));
      if (full_) {
        const Eigen::VectorXd& goal = *s.goal;
        for (int i = 0; i < 7; ++i) row.push_back(rounded(goal(i) - (*s.q)(i)));
        for (int i = 0; i < 7; ++i) row.push_back(rounded((*s.tau)(i)));
        if (belief_) {
          const Eigen::VectorXd& mu = s.belief->mu;
          for (int i = 0; i < 7; ++i) row.push_back(rounded(goal(i) - mu(i)));
          for (int i = 0; i < 7; ++i) row.push_back(rounded(mu(i) - (*s.q)(i)));
          row.push_back(rounded(s.belief->free_energy));
        }
        if (images_) row.push_back(rounded(imagined_ ? s.goal_image_error : s.belief->image_error));
      }
      rows_.push_back(std::move(row));
    }
    // The last sample of a goal: its strip entry.
    if (full_ && images_ && next_end_ < ends_.size() && std::abs(s.t_s - ends_[next_end_]) < 0.5 * dt_) {
      ++next_end_;
      nlohmann::ordered_json entry;
      entry["t_s"] = rounded(s.t_s);
      entry["width"] = width_;
      entry["height"] = height_;
      entry["camera"] = gray8_base64(camera_);
      const auto predicted = s.belief ? s.belief->predicted_image : std::span<const float>();
      entry["predicted"] = predicted.size() == camera_.size() ? gray8_base64(predicted) : std::string();
      strip_.push_back(std::move(entry));
    }
  }
  nlohmann::ordered_json curves() const {
    return {{"sample_s", kCurveSampleS}, {"columns", columns_}, {"rows", rows_}};
  }
  const nlohmann::ordered_json& strip() const { return strip_; }

 private:
  bool full_, belief_, images_, imagined_;
  double dt_;
  long every_;
  long count_ = 0;
  std::vector<std::string> columns_;
  nlohmann::ordered_json rows_ = nlohmann::ordered_json::array();
  nlohmann::ordered_json strip_ = nlohmann::ordered_json::array();
  std::vector<double> ends_;
  std::size_t next_end_ = 0;
  std::vector<float> camera_;
  int width_ = 0, height_ = 0;
};

Eigen::VectorXd per_joint(const std::vector<double>& v, int n) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  if (v.empty()) return out;
  if (static_cast<int>(v.size()) != n) throw std::invalid_argument("report job: a per-joint value needs 7 entries");
  for (int i = 0; i < n; ++i) out(i) = v[static_cast<std::size_t>(i)];
  return out;
}

}  // namespace

nlohmann::ordered_json run_job(const JobSpec& spec, const std::string& fingerprint) {
  const ControllerInfo* info = find_controller(spec.controller);
  if (!info) throw std::invalid_argument("report job " + spec.key + ": unknown controller '" + spec.controller + "'");
  plant::ArmLoadOptions load;
  load.with_hand = model_hand();  // the arm the compiled-in model was trained on
  plant::ArmDescription arm = plant::load_shipped_arm(load);
  for (auto& j : arm.joints) j.effort *= spec.tau_max_scale;
  const int n = arm.dof();

  plant::PlantConfig cfg;
  cfg.gravity = Eigen::Vector3d(0, 0, -spec.gravity);
  cfg.gravity_compensation = info->robot_gravity_compensation;
  cfg.stiffness = per_joint(spec.stiffness, n);
  cfg.armature = Eigen::VectorXd::Constant(n, 0.1);  // `maif sim`'s default
  cfg.noise_q_var = Eigen::VectorXd::Constant(n, spec.noise_q);
  cfg.noise_qdot_var = Eigen::VectorXd::Zero(n);
  cfg.q_bias = per_joint(spec.q_bias, n);
  cfg.seed = spec.seed;
  plant::Plant plant(arm, cfg);

  ControllerOptions options;
  options.dt_s = cfg.control_period_s;
  options.tau_max_scale = spec.tau_max_scale;
  options.bpc_goal_time_constant_s = spec.bpc_goal_filter_s;
  options.maif.joint_noise_sd = std::sqrt(spec.noise_q);
  auto controller = make_controller(spec.controller, arm, options);
  MentalSimulation* imaginer = nullptr;
  if (spec.imagine) {
    imaginer = dynamic_cast<MentalSimulation*>(controller.get());
    if (!imaginer) throw std::invalid_argument("report job " + spec.key + ": imagined run needs MAIF");
  }
  LoopOptions loop_options;
  loop_options.imagine = imaginer;
  if (spec.camera) {
    plant::CameraFeedConfig cam;  // `maif sim`'s defaults: 128 x 128 at 10 Hz
    cam.camera.placement.width = cam.camera.placement.height = 128;
    cam.camera.supersampling = model_camera_supersampling();  // the camera the model was trained on
    cam.rate_hz = 10.0;
    cam.disturbance.noise_variance = spec.visual_noise;
    cam.disturbance.occluded = spec.occluded;
    cam.disturbance.seed = spec.seed;
    loop_options.camera = cam;
  }
  ClosedLoop loop(plant, *controller, loop_options);
  ReachRecorder reach;
  const BeliefView* belief = controller->belief();
  CurveRecorder curves(spec.full_record, belief != nullptr, belief && belief->predicts_images && spec.camera,
                       spec.imagine, cfg.control_period_s);
  loop.add(reach);
  loop.add(curves);
  loop.run(spec.episode);
  const EpisodeOutcome& o = reach.outcome();

  nlohmann::ordered_json j;
  j["key"] = spec.key;
  j["fingerprint"] = fingerprint;
  nlohmann::ordered_json metrics = to_json(o.metrics);
  // Rounded like the curves, so that the file is compact and its numbers print the same everywhere.
  for (auto& g : metrics["goals"])
    for (auto& [k, v] : g.items())
      if (v.is_number_float()) v = rounded(v.get<double>());
  for (const char* k : {"ee_rmse_m", "max_abs_tau_nm", "max_abs_dtau_nm_per_s"}) metrics[k] = rounded(metrics[k].get<double>());
  j["metrics"] = metrics;
  j["nan_steps"] = o.nan_steps;
  j["faults"] = o.faults;
  j["max_abs_motor_tau_nm"] = rounded(o.max_motor_tau);
  j["curves"] = curves.curves();
  j["strip"] = curves.strip();
  return j;
}

std::string base64_encode(const unsigned char* data, std::size_t size) {
  static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned v = (static_cast<unsigned>(data[i]) << 16) | (i + 1 < size ? static_cast<unsigned>(data[i + 1]) << 8 : 0u) |
                       (i + 2 < size ? static_cast<unsigned>(data[i + 2]) : 0u);
    out += alphabet[(v >> 18) & 63];
    out += alphabet[(v >> 12) & 63];
    out += i + 1 < size ? alphabet[(v >> 6) & 63] : '=';
    out += i + 2 < size ? alphabet[v & 63] : '=';
  }
  return out;
}

std::string base64_decode(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  if (text.size() % 4 != 0) throw std::invalid_argument("base64: length is not a multiple of 4");
  std::string out;
  for (std::size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + static_cast<std::size_t>(k)];
      v[k] = c == '=' && i + 4 == text.size() && k >= 2 ? 0 : value(c);
      if (v[k] < 0) throw std::invalid_argument("base64: invalid character");
    }
    const unsigned bits = (static_cast<unsigned>(v[0]) << 18) | (static_cast<unsigned>(v[1]) << 12) |
                          (static_cast<unsigned>(v[2]) << 6) | static_cast<unsigned>(v[3]);
    out += static_cast<char>((bits >> 16) & 255);
    if (text[i + 2] != '=') out += static_cast<char>((bits >> 8) & 255);
    if (text[i + 3] != '=') out += static_cast<char>(bits & 255);
  }
  return out;
}

}  // namespace maif::app
