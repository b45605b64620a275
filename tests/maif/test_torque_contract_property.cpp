// The torque contract under any input (issue 15): 10^6 seeded random sensor samples per controller --
// sane stretches broken by bursts of NaN, +-Inf, 1e30, denormals, out-of-range angles, huge
// velocities, non-finite goals and (MAIF) images with NaN or Inf pixels -- fed to PAIF, BPC and MAIF
// (the small fixture model, every step visual). On every step: the torque is finite, within tau_max
// and within the rate limit of the previous step's torque; a non-finite input raises the fault flag.
// After every burst, control resumes (a step without a fault) on the first sane step; and a burst of
// non-finite inputs leaves no trace: a twin controller that never saw it sends the same torque bits.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "maif/kernel/bpc.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/kernel/paif.hpp"
#include "tiny_model.hpp"

namespace {

using maif::kernel::filled;
using maif::kernel::JointLimits;
using maif::kernel::JointSensors;
using maif::kernel::JointVector;
using maif::kernel::panda_joint_limits;

constexpr std::size_t image_size = maif::test::TinyModel::image_size;

enum class Corruption { nan, pos_inf, neg_inf, huge, denormal, angle_out_of_range, huge_velocity, nan_goal,
                        nan_pixels, inf_pixels };
constexpr int corruption_kinds = 10;

constexpr bool non_finite(Corruption c) {
  return c == Corruption::nan || c == Corruption::pos_inf || c == Corruption::neg_inf || c == Corruption::nan_goal ||
         c == Corruption::nan_pixels || c == Corruption::inf_pixels;
}

// One step's inputs: joints, goal, camera frame; `corruption` set during a burst.
template <class T>
struct Sample {
  JointSensors<T, 7> sensors{};
  JointVector<T, 7> goal{};
  std::array<T, image_size> image{};
  bool corrupted = false;
  Corruption corruption = Corruption::nan;
};

// Sane stretches of 50-600 steps around a slowly changing pose, then a burst of 1-30 corrupted steps of
// one kind (a random subset of the joints or pixels hit on each step), and so on.
template <class T>
class InputStream {
 public:
  explicit InputStream(std::uint32_t seed) : rng_(seed) { next_stretch(); }

  Sample<T> next() {
    if (left_ == 0) {
      in_burst_ = !in_burst_;
      if (in_burst_) {
        burst_kind_ = static_cast<Corruption>(std::uniform_int_distribution<int>(0, corruption_kinds - 1)(rng_));
        left_ = std::uniform_int_distribution<int>(1, 30)(rng_);
      } else {
        next_stretch();
      }
    }
    --left_;
    Sample<T> s;
    std::normal_distribution<double> jitter(0.0, 0.002);
    for (std::size_t j = 0; j < 7; ++j) {
      s.sensors.q[j] = T(pose_[j] + jitter(rng_));
      s.sensors.qdot[j] = T(10 * jitter(rng_));
      s.goal[j] = T(goal_[j]);
    }
    for (std::size_t p = 0; p < image_size; ++p) s.image[p] = T(0.5 + 0.4 * std::sin(double(p) + pose_[0]));
    if (in_burst_) corrupt(s);
    return s;
  }

  bool in_burst() const { return in_burst_; }

 private:
  void next_stretch() {
    std::uniform_real_distribution<double> angle(-1.0, 1.0);
    for (std::size_t j = 0; j < 7; ++j) {
      pose_[j] = angle(rng_);
      goal_[j] = pose_[j] + 0.3 * angle(rng_);
    }
    left_ = std::uniform_int_distribution<int>(50, 600)(rng_);
  }

  void corrupt(Sample<T>& s) {
    s.corrupted = true;
    s.corruption = burst_kind_;
    std::uniform_int_distribution<int> joint(0, 6), pixel(0, int(image_size) - 1), count(1, 7);
    const int hits = count(rng_);
    for (int h = 0; h < hits; ++h) {
      const auto j = static_cast<std::size_t>(joint(rng_));
      const bool velocity = (h % 2) == 1;
      T& x = velocity ? s.sensors.qdot[j] : s.sensors.q[j];
      switch (burst_kind_) {
        case Corruption::nan: x = std::numeric_limits<T>::quiet_NaN(); break;
        case Corruption::pos_inf: x = std::numeric_limits<T>::infinity(); break;
        case Corruption::neg_inf: x = -std::numeric_limits<T>::infinity(); break;
        case Corruption::huge: x = T(h % 3 == 0 ? -1e30 : 1e30); break;
        case Corruption::denormal: x = std::numeric_limits<T>::denorm_min() * T(h + 1); break;
        case Corruption::angle_out_of_range: s.sensors.q[j] = T(h % 2 ? -50.0 : 50.0); break;
        case Corruption::huge_velocity: s.sensors.qdot[j] = T(h % 2 ? -1e6 : 1e6); break;
        case Corruption::nan_goal: s.goal[j] = std::numeric_limits<T>::quiet_NaN(); break;
        case Corruption::nan_pixels: s.image[static_cast<std::size_t>(pixel(rng_))] = std::numeric_limits<T>::quiet_NaN(); break;
        case Corruption::inf_pixels: s.image[static_cast<std::size_t>(pixel(rng_))] = std::numeric_limits<T>::infinity(); break;
      }
    }
  }

  std::mt19937 rng_;
  std::array<double, 7> pose_{}, goal_{};
  int left_ = 0;
  bool in_burst_ = false;
  Corruption burst_kind_ = Corruption::nan;
};

struct ContractReport {
  long steps = 0, violations = 0, missed_fault_flags = 0, faults = 0, bursts = 0;
  int worst_recovery_steps = 0;  // sane steps after a burst until the first step without a fault
  std::array<int, corruption_kinds> worst_recovery_by_kind{};
  long twin_mismatches = 0;  // sane steps whose torque differs from the twin's
};

// Runs `steps` samples through two copies of one controller and checks the contract on the first.
// `step(copy, sample) -> output`. The twin (copy 1) never sees the steps of a non-finite burst: since a
// fault step must leave the state as it was, both copies must then send the same torque bits on every
// sane step. `reads_image`: the controller reads the camera frame (a non-finite pixel is then a
// non-finite input to it; for the others such a burst is sane input).
template <class T, class Step>
ContractReport check_contract(std::uint32_t seed, long steps, T dt, bool reads_image, Step&& step) {
  const JointLimits<T, 7> limits = panda_joint_limits<T>();
  const T rate_slack = std::numeric_limits<T>::epsilon() * T(1000);
  InputStream<T> inputs(seed);
  ContractReport r;
  JointVector<T, 7> last = filled<T, 7>(T(0));
  bool recovering = false;
  int recovery_steps = 0;
  Corruption last_kind = Corruption::nan;
  for (long k = 0; k < steps; ++k) {
    const Sample<T> s = inputs.next();
    const bool pixels = s.corruption == Corruption::nan_pixels || s.corruption == Corruption::inf_pixels;
    const bool bad = s.corrupted && (reads_image || !pixels);
    const bool must_fault = bad && non_finite(s.corruption);
    const auto out = step(0, s);
    const bool twin_sees_it = !must_fault;
    decltype(out) twin = twin_sees_it ? step(1, s) : out;
    ++r.steps;
    if (out.status.fault()) ++r.faults;
    for (std::size_t i = 0; i < 7; ++i) {
      const T tau = out.torque[i];
      const bool ok = std::isfinite(tau) && std::abs(tau) <= limits.tau_max[i] &&
                      std::abs(tau - last[i]) <= limits.dtau_max[i] * dt * (T(1) + rate_slack);
      if (!ok) ++r.violations;
    }
    last = out.torque;
    if (bad) {
      if (!recovering) ++r.bursts;
      recovering = true;
      recovery_steps = 0;
      last_kind = s.corruption;
      if (must_fault && !out.status.non_finite_input) ++r.missed_fault_flags;
      continue;
    }
    if (out.torque != twin.torque) ++r.twin_mismatches;
    if (recovering) {
      ++recovery_steps;
      if (!out.status.fault()) {
        recovering = false;
        if (recovery_steps > r.worst_recovery_steps) r.worst_recovery_steps = recovery_steps;
        int& by_kind = r.worst_recovery_by_kind[static_cast<std::size_t>(last_kind)];
        if (recovery_steps > by_kind) by_kind = recovery_steps;
      }
    }
  }
  return r;
}

void check_report(const ContractReport& r, int recovery_bound) {
  INFO("steps " << r.steps << ", bursts " << r.bursts << ", faults " << r.faults << ", worst recovery "
                << r.worst_recovery_steps << " steps");
  std::string by_kind;
  for (int k = 0; k < corruption_kinds; ++k)
    by_kind.append(1, ' ').append(std::to_string(r.worst_recovery_by_kind[static_cast<std::size_t>(k)]));
  INFO("worst recovery per corruption kind (nan, +inf, -inf, 1e30, denormal, angle, velocity, goal, NaN pixel, "
       "Inf pixel):" << by_kind);
  CHECK(r.steps == 1'000'000);
  CHECK(r.violations == 0);
  CHECK(r.missed_fault_flags == 0);
  CHECK(r.bursts > 1000);
  CHECK(r.faults > 0);
  CHECK(r.worst_recovery_steps <= recovery_bound);
  CHECK(r.twin_mismatches == 0);
}

// The report of a joint-space controller (PAIF, BPC: step(state, sensors, goal)) on the stream `seed`.
template <class Controller>
ContractReport check_joint_controller(const Controller& controller, std::uint32_t seed) {
  std::array<typename Controller::State, 2> state;
  for (auto& st : state) controller.reset(st, JointSensors<double, 7>{});
  return check_contract<double>(seed, 1'000'000, 0.001, false, [&](int copy, const Sample<double>& s) {
    return controller.step(state[static_cast<std::size_t>(copy)], s.sensors, s.goal);
  });
}

}  // namespace

TEST_CASE("PAIF: the torque contract holds for 10^6 random inputs, and control resumes after every burst") {
  const maif::kernel::Paif<double, 7> paif(maif::kernel::PaifParameters<double, 7>{}, panda_joint_limits<double>());
  // Non-finite inputs never enter the state, so the first sane step runs the law again; finite
  // absurd values do enter it, and the integrator clamping keeps the action at the torque sent.
  check_report(check_joint_controller(paif, 101u), 1);
}

TEST_CASE("BPC: the torque contract holds for 10^6 random inputs, and control resumes after every burst") {
  const maif::kernel::Bpc<double, 7> bpc(maif::kernel::libfranka_joint_impedance<double>(), panda_joint_limits<double>());
  check_report(check_joint_controller(bpc, 102u), 1);
}

TEST_CASE("MAIF (fixture model, image every step): the torque contract holds for 10^6 random inputs") {
  using namespace maif::kernel;
  using maif::test::TinyModel;
  MaifParameters<double, TinyModel> p;
  p.k_v = 0.5;
  p.visual_period = 1;
  const Maif<double, TinyModel> maif(p, panda_joint_limits<double>());
  const std::array<double, 4> z0{0.1, -0.1, 0.2, 0.0};
  std::array<std::unique_ptr<MaifState<double, TinyModel>>, 2> state;
  std::array<std::unique_ptr<MaifWorkspace<double, TinyModel>>, 2> ws;
  for (std::size_t c = 0; c < 2; ++c) {
    state[c] = std::make_unique<MaifState<double, TinyModel>>();
    ws[c] = std::make_unique<MaifWorkspace<double, TinyModel>>();
    REQUIRE(!maif.reset(*state[c], z0.data(), JointSensors<double, 7>{}).fault());
  }
  std::array<double, image_size> goal_image{};
  goal_image.fill(0.5);
  const auto r = check_contract<double>(103u, 1'000'000, 0.001, true, [&](int copy, const Sample<double>& s) {
    const auto c = static_cast<std::size_t>(copy);
    return maif.step(*state[c], *ws[c], s.sensors, s.image.data(), MaifGoal<double, 7>{s.goal, goal_image.data()});
  });
  check_report(r, 1);
}
