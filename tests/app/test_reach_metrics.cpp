// The reaching measures of app/reach_metrics on synthetic runs whose answers are known in closed form:
// an exponential approach (settle time = tau ln(e0 / band)), an under-damped second-order approach
// (overshoot = D exp(-pi zeta / sqrt(1 - zeta^2))), a goal never reached, and hand-checkable torques.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "reach_metrics.hpp"

using maif::app::compute_reach_metrics;
using maif::app::ReachSample;

namespace {

constexpr double kDt = 0.001;

ReachSample at_rest(double t, int joints = 7) {
  ReachSample s;
  s.t_s = t;
  s.q = Eigen::VectorXd::Zero(joints);
  s.q_goal = Eigen::VectorXd::Zero(joints);
  s.tau = Eigen::VectorXd::Zero(joints);
  return s;
}

}  // namespace

TEST_CASE("reach metrics: exponential approach settles at tau ln(e0 / 1 cm)") {
  // Flange moves along x from 0 to the goal at 0.3 m: error e(t) = 0.3 exp(-t / 0.4).
  const double e0 = 0.3;
  const double tau = 0.4;
  std::vector<ReachSample> samples;
  for (int k = 0; k <= 4000; ++k) {
    ReachSample s = at_rest(k * kDt);
    s.flange_goal = Eigen::Vector3d(e0, 0.0, 0.0);
    s.flange = Eigen::Vector3d(e0 - e0 * std::exp(-s.t_s / tau), 0.0, 0.0);
    samples.push_back(s);
  }
  const auto m = compute_reach_metrics(samples, {0.0});
  REQUIRE(m.goals.size() == 1);
  const double expected = tau * std::log(e0 / 0.01);  // 1.3605 s
  REQUIRE(m.goals[0].settle_time_s.has_value());
  CHECK(*m.goals[0].settle_time_s == doctest::Approx(expected).epsilon(kDt / expected));
  CHECK(*m.goals[0].settle_time_s >= expected);  // first sample strictly inside the band
  CHECK(m.goals[0].ee_error_final_m == doctest::Approx(e0 * std::exp(-4.0 / tau)).epsilon(1e-9));
  CHECK(m.goals[0].overshoot_m == 0.0);  // monotone approach
  CHECK(m.goals[0].end_s == doctest::Approx(4.0));
  // RMSE of 0.3 exp(-t/0.4) over [0, 4]: sqrt(e0^2 tau / 2 (1 - exp(-2 T / tau)) / T)
  const double rmse = std::sqrt(e0 * e0 * tau / 2.0 * (1.0 - std::exp(-2.0 * 4.0 / tau)) / 4.0);
  CHECK(m.ee_rmse_m == doctest::Approx(rmse).epsilon(2e-3));
}

TEST_CASE("reach metrics: under-damped approach overshoots by D exp(-pi zeta / sqrt(1 - zeta^2))") {
  // Flange travels D = 0.2 m along a diagonal direction as a second-order step response.
  const double distance = 0.2;
  const double zeta = 0.3;
  const double wn = 8.0;
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const Eigen::Vector3d p0(0.3, -0.1, 0.5);
  const Eigen::Vector3d dir = Eigen::Vector3d(1.0, 2.0, -2.0).normalized();
  std::vector<ReachSample> samples;
  for (int k = 0; k <= 3000; ++k) {
    ReachSample s = at_rest(1.0 + k * kDt);  // the goal starts at t = 1 s
    const double t = k * kDt;
    const double y = 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    s.flange = p0 + distance * y * dir;
    s.flange_goal = p0 + distance * dir;
    samples.push_back(s);
  }
  const auto m = compute_reach_metrics(samples, {1.0});
  const double expected = distance * std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));  // 0.0745 m
  CHECK(m.goals[0].overshoot_m == doctest::Approx(expected).epsilon(1e-4));
  // settles when the envelope D exp(-zeta wn t) sqrt(1 + ...) falls inside 1 cm, i.e. after the peaks
  REQUIRE(m.goals[0].settle_time_s.has_value());
  CHECK(*m.goals[0].settle_time_s > M_PI / wd);  // not before the first peak
  CHECK(*m.goals[0].settle_time_s < 3.0);
}

TEST_CASE("reach metrics: a goal not reached has no settle time (JSON null); re-entries do not count") {
  std::vector<ReachSample> samples;
  for (int k = 0; k < 2000; ++k) {
    ReachSample s = at_rest(k * kDt);
    s.flange_goal = Eigen::Vector3d(0.0, 0.0, 0.0);
    // goal 1 (t < 1 s): inside the band from 0.2 s, out again at 0.5-0.6 s, then in for good
    // goal 2 (t >= 1 s): 5 cm away throughout
    double e = 0.0;
    if (s.t_s < 1.0) {
      e = (s.t_s < 0.2) ? 0.05 : (s.t_s >= 0.5 && s.t_s < 0.6) ? 0.02 : 0.005;
    } else {
      e = 0.05;
    }
    s.flange = Eigen::Vector3d(0.0, e, 0.0);
    samples.push_back(s);
  }
  const auto m = compute_reach_metrics(samples, {0.0, 1.0});
  REQUIRE(m.goals.size() == 2);
  REQUIRE(m.goals[0].settle_time_s.has_value());
  CHECK(*m.goals[0].settle_time_s == doctest::Approx(0.6));
  CHECK_FALSE(m.goals[1].settle_time_s.has_value());
  CHECK(m.goals[1].ee_error_final_m == doctest::Approx(0.05));
  CHECK(m.goals[1].overshoot_m == 0.0);  // it never moved, so it never went past the goal
  const auto j = maif::app::to_json(m);
  CHECK(j["goals"][1]["settle_time_s"].is_null());
  CHECK(j["goals"][0]["settle_time_s"].get<double>() == doctest::Approx(0.6));
  CHECK_FALSE(j["goals"][0].contains("belief_error_final_rad"));
}

TEST_CASE("reach metrics: a goal that asks for no flange travel reports its largest excursion as overshoot") {
  std::vector<ReachSample> samples;
  for (int k = 0; k < 1000; ++k) {
    ReachSample s = at_rest(k * kDt);
    s.flange_goal = Eigen::Vector3d(0.4, 0.0, 0.6);
    s.flange = s.flange_goal + Eigen::Vector3d(0.0, 0.0, 0.03 * std::sin(M_PI * s.t_s));  // up 3 cm, back
    samples.push_back(s);
  }
  const auto m = compute_reach_metrics(samples, {0.0});
  CHECK(m.goals[0].overshoot_m == doctest::Approx(0.03).epsilon(1e-4));
}

TEST_CASE("reach metrics: joint error norm, belief error, torque and torque-rate maxima by hand") {
  std::vector<ReachSample> samples;
  for (int k = 0; k < 4; ++k) {
    ReachSample s = at_rest(0.5 + k * kDt, 2);
    s.q_goal = Eigen::Vector2d(1.0, -1.0);
    s.q = Eigen::Vector2d(0.7, -0.6);             // q_d - q = (0.3, -0.4): norm 0.5
    s.belief = Eigen::Vector2d(0.76, -0.52);      // mu - q = (0.06, 0.08): norm 0.1
    s.tau = Eigen::Vector2d(0.5 * k, -1.0 * k);   // -1 N m per ms on joint 2: 1000 N m/s
    if (k == 3) s.tau(0) = -4.0;                  // joint 1 jumps 1 -> -4: 5000 N m/s
    samples.push_back(s);
  }
  ReachSample warmup = at_rest(0.0, 2);  // before the first goal: ignored
  warmup.q_goal = Eigen::Vector2d(1.0, -1.0);
  warmup.q = Eigen::Vector2d(0.7, -0.6);
  warmup.belief = Eigen::Vector2d(0.0, 0.0);
  warmup.tau = Eigen::Vector2d(80.0, 0.0);
  samples.insert(samples.begin(), warmup);
  const auto m = compute_reach_metrics(samples, {0.5});
  CHECK(m.goals[0].q_error_final_rad == doctest::Approx(0.5));
  REQUIRE(m.goals[0].belief_error_final_rad.has_value());
  CHECK(*m.goals[0].belief_error_final_rad == doctest::Approx(0.1));
  CHECK(m.max_abs_tau_nm == doctest::Approx(4.0));
  CHECK(m.max_abs_dtau_nm_per_s == doctest::Approx(5000.0));
}

TEST_CASE("reach metrics: bad input is rejected with a reason") {
  std::vector<ReachSample> samples = {at_rest(0.0), at_rest(0.001)};
  CHECK_THROWS_AS(compute_reach_metrics({}, {0.0}), std::invalid_argument);
  CHECK_THROWS_AS(compute_reach_metrics(samples, {}), std::invalid_argument);
  CHECK_THROWS_AS(compute_reach_metrics(samples, {0.0, 0.0}), std::invalid_argument);
  CHECK_THROWS_AS(compute_reach_metrics(samples, {0.0, 5.0}), std::invalid_argument);  // goal 2 has no samples
  auto unsorted = samples;
  unsorted[1].t_s = 0.0;
  CHECK_THROWS_AS(compute_reach_metrics(unsorted, {0.0}), std::invalid_argument);
  auto sizes = samples;
  sizes[1].tau = Eigen::VectorXd::Zero(6);
  CHECK_THROWS_AS(compute_reach_metrics(sizes, {0.0}), std::invalid_argument);
  auto nan = samples;
  nan[1].flange(2) = std::nan("");
  CHECK_THROWS_WITH_AS(compute_reach_metrics(nan, {0.0}), "reach metrics: non-finite value (sample 1)",
                       std::invalid_argument);
}
