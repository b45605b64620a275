// The MAIF step (maif/kernel/maif.hpp) on the generated random-init models of both architectures,
// compiled side by side: one step against an independent implementation built from the nets
// trainer's layers (double), the belief update lowering the sensory prediction error (warm-up) and
// the goal error (mental simulation), the visual period, faults, no allocation, the fast path against
// the reference path, and float against double along a 2 s closed loop.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "allocation_counter.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/nets/model_io.hpp"
#include "maif/nets/network.hpp"
#include "model_fixtures.hpp"
#include "toy_joints.hpp"

namespace {

using namespace maif::kernel;
using MvaeModel = maif::model::mvae128_random;
using PaperModel = maif::model::paper_random;

template <class T>
JointLimits<T, 7> wide_limits() {  // limits that never act, for checking the law itself
  return JointLimits<T, 7>{filled<T, 7>(T(1e9)), filled<T, 7>(T(1e12))};
}

// Everything a test needs for one controller, kept off the stack.
template <class T, class Model, DecoderPath P = DecoderPath::fast>
struct Rig {
  Maif<T, Model, P> maif;
  MaifState<T, Model> state{};
  MaifWorkspace<T, Model> ws{};
  std::vector<T> image = std::vector<T>(Model::image_size), goal_image = std::vector<T>(Model::image_size);
  Rig(const MaifParameters<T, Model>& p, const JointLimits<T, 7>& limits) : maif(p, limits) {}
};

template <class T, class Model>
std::array<T, Model::latent_size> seeded_latent(double phase, double scale) {
  std::array<T, Model::latent_size> z{};
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = T(scale * std::sin(0.41 * static_cast<double>(i) + phase));
  return z;
}

// z + 0.1 * a fixed direction: close enough to z for the random decoders to be locally well-posed.
template <class T, std::size_t L>
std::array<T, L> nearby(const std::array<T, L>& z) {
  std::array<T, L> out = z;
  for (std::size_t i = 0; i < L; ++i) out[i] += T(0.1 * std::sin(1.3 * static_cast<double>(i) + 2.1));
  return out;
}

// g_q(z) in rad and g_v(z) through the kernel's own decoders (the target a test asks z to explain).
template <class T, class Model>
void decode(const std::array<T, Model::latent_size>& z, JointVector<T, 7>& q, std::vector<T>& image) {
  auto ws = std::make_unique<MaifWorkspace<T, Model>>();
  decoder_forward<DecoderPath::reference>(z.data(), ws->proprio);
  decoder_forward<DecoderPath::reference>(z.data(), ws->visual);
  for (std::size_t j = 0; j < 7; ++j) q[j] = T(Model::q_mean[j]) + T(Model::q_std[j]) * ws->proprio.output()[j];
  image.assign(ws->visual.output(), ws->visual.output() + Model::image_size);
}

template <class T>
double distance(const JointVector<T, 7>& a, const JointVector<T, 7>& b) {
  double s = 0;
  for (std::size_t j = 0; j < 7; ++j) s += (double(a[j]) - double(b[j])) * (double(a[j]) - double(b[j]));
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("MAIF step: equals an independent implementation from the trainer's layers (double, mvae128)") {
  using M = MvaeModel;
  const maif::nets::TrainedModel trained = maif::nets::load_model(maif::test::weights_path<M>());
  const auto dec_v = maif::nets::cast_network<double>(trained.model.dec_v);
  const auto dec_q = maif::nets::cast_network<double>(trained.model.dec_q);

  MaifParameters<double, M> p;
  p.k_q = 0.7;
  p.k_v = 0.3;
  p.z_rate = 40;
  p.k_mu = 9;
  p.k_a = 500;
  p.dt = 0.002;
  p.var_qdot = {1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7};
  p.var_mu = filled<double, 7>(2.0);
  p.var_muprime = filled<double, 7>(1.5);
  REQUIRE(parameters_error(p) == nullptr);
  auto rig = std::make_unique<Rig<double, M>>(p, wide_limits<double>());

  const auto z0 = seeded_latent<double, M>(0.2, 0.7);
  JointSensors<double, 7> sensors{{0.3, -0.2, 0.1, -1.4, 0.05, 1.2, 0.4}, {0.1, -0.3, 0.2, 0.0, 0.4, -0.1, 0.2}};
  for (std::size_t i = 0; i < M::image_size; ++i) {
    rig->image[i] = 0.5 + 0.4 * std::sin(0.013 * static_cast<double>(i));
    rig->goal_image[i] = 0.5 + 0.4 * std::cos(0.007 * static_cast<double>(i));
  }
  const MaifGoal<double, 7> goal{{1, 0.5, 0, -2, 0, 2.5, 0}, rig->goal_image.data()};
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), sensors).fault());
  rig->state.mu_double_prime = {0.05, -0.02, 0.0, 0.01, 0.03, -0.04, 0.02};
  rig->state.action = {1, -2, 0.5, 3, -0.2, 0.1, 0};
  const MaifState<double, M> before = rig->state;
  const auto out = rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), goal);
  REQUIRE(!out.status.fault());
  CHECK(out.visual_updated);

  // The independent computation, term by term from the paper's equations.
  maif::nets::Matrix<double> z(256, 1);
  for (int i = 0; i < 256; ++i) z(i, 0) = z0[static_cast<std::size_t>(i)];
  maif::nets::NetworkTape<double> tv, tq;
  maif::nets::forward(dec_v, z, tv);
  maif::nets::forward(dec_q, z, tq);
  std::array<double, 7> mu{}, p_q{};
  maif::nets::Matrix<double> cq(7, 1), cv(M::image_size, 1);
  for (int j = 0; j < 7; ++j) {
    mu[j] = M::q_mean[j] + double(M::q_std[j]) * tq.output()(j, 0);
    p_q[j] = 1.0 / double(M::sigma_q[j]);  // the random fixture has no zero joint variance
    cq(j, 0) = p.k_q * M::q_std[j] * p_q[j] * ((sensors.q[j] - mu[j]) + (goal.q[j] - mu[j]));
  }
  double weighted = 0, sq = 0;
  for (std::size_t i = 0; i < M::image_size; ++i) {
    const double w = std::sqrt(double(M::sigma_v[i])) / p.visual_mask_scale;
    const double g = tv.output()(static_cast<Eigen::Index>(i), 0);
    cv(static_cast<Eigen::Index>(i), 0) = p.k_v * w * ((rig->image[i] - g) + (rig->goal_image[i] - g));
    weighted += w * (rig->image[i] - g) * (rig->image[i] - g);
    sq += (rig->image[i] - g) * (rig->image[i] - g);
  }
  maif::nets::Matrix<double> dzq, dzv;
  maif::nets::backward(dec_q, tq, cq, nullptr, &dzq);
  maif::nets::backward(dec_v, tv, cv, nullptr, &dzv);
  for (int i = 0; i < 256; ++i) {
    const double expected = z0[static_cast<std::size_t>(i)] + p.dt * p.z_rate * (dzq(i, 0) + dzv(i, 0));
    CHECK(rig->state.z[static_cast<std::size_t>(i)] == doctest::Approx(expected).epsilon(1e-10));
  }
  double free_energy = weighted;
  for (std::size_t j = 0; j < 7; ++j) {
    const double p_qd = 1 / p.var_qdot[j], p_mu = 1 / p.var_mu[j], p_mup = 1 / p.var_muprime[j];
    const double e_q = sensors.q[j] - mu[j], e_qd = sensors.qdot[j] - before.mu_prime[j];
    const double e_mu = before.mu_prime[j] + mu[j] - goal.q[j];
    const double e_mup = before.mu_double_prime[j] + before.mu_prime[j];
    const double mu_prime = before.mu_prime[j] + p.dt * (before.mu_double_prime[j] + p.k_mu * (p_qd * e_qd - p_mu * e_mu - p_mup * e_mup));
    const double mu_double_prime = before.mu_double_prime[j] - p.dt * p.k_mu * p_mup * e_mup;
    const double u = before.action[j] - p.dt * p.k_a * (p_q[j] * e_q + p_qd * e_qd);
    free_energy += p_q[j] * e_q * e_q + p_qd * e_qd * e_qd + p_mu * e_mu * e_mu + p_mup * e_mup * e_mup;
    CHECK(out.mu[j] == doctest::Approx(mu[j]).epsilon(1e-12));
    CHECK(rig->state.mu_prime[j] == doctest::Approx(mu_prime).epsilon(1e-12));
    CHECK(rig->state.mu_double_prime[j] == doctest::Approx(mu_double_prime).epsilon(1e-12));
    CHECK(out.torque[j] == doctest::Approx(u).epsilon(1e-12));
    CHECK(rig->state.action[j] == doctest::Approx(u).epsilon(1e-12));
  }
  CHECK(out.free_energy == doctest::Approx(free_energy).epsilon(1e-10));
  CHECK(out.image_error == doctest::Approx(sq / M::image_size).epsilon(1e-10));
  CHECK(rig->state.step_count == 1);
}

TEST_CASE("MAIF pixel precisions: the paper code's std mask and the paper text's floored inverse variance") {
  using M = PaperModel;
  MaifParameters<float, M> p;
  auto mask = std::make_unique<Maif<float, M>>(p, panda_joint_limits<float>());
  p.pixel_weighting = PixelWeighting::inverse_variance;
  p.var_v_min = 0.01f;
  auto inverse = std::make_unique<Maif<float, M>>(p, panda_joint_limits<float>());
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < M::image_size; ++i) {
    const float var = M::sigma_v[i];
    zeros += var == 0.0f;
    // Bit for bit what the formulas give in float (the std mask reads the generator's baked square roots).
    CHECK(mask->pixel_precision(i) == std::sqrt(var) / 0.0135f);
    CHECK(inverse->pixel_precision(i) == 1.0f / std::fmax(var, 0.01f));
  }
  CHECK(zeros > 0);  // the fixture has static background pixels; both rules keep them finite
}

TEST_CASE_TEMPLATE("MAIF warm-up: the belief update explains the sensors (both architectures)", M, MvaeModel,
                   PaperModel) {
  // Sensors generated by the model itself at z*, so that some z explains them exactly; z starts
  // near z* (random decoders have local minima far from it). Gradient descent on the precision-
  // weighted errors must bring g_q(z) to the sensed joints.
  MaifParameters<double, M> p;
  p.z_rate = 20;
  auto rig = std::make_unique<Rig<double, M>>(p, panda_joint_limits<double>());
  const auto z_star = seeded_latent<double, M>(0.9, 0.5);
  JointSensors<double, 7> sensors{};
  decode<double, M>(z_star, sensors.q, rig->image);
  const auto z0 = nearby(z_star);
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), sensors).fault());
  const double joint_error_0 = distance(rig->maif.decode_joints(rig->state, rig->ws), sensors.q);
  REQUIRE(!rig->maif.warm_up(rig->state, rig->ws, sensors, rig->image.data(), 300).fault());
  const double joint_error_1 = distance(rig->maif.decode_joints(rig->state, rig->ws), sensors.q);
  MESSAGE("joint prediction error " << joint_error_0 << " rad -> " << joint_error_1 << " rad after 300 warm-up iterations");
  CHECK(joint_error_1 < 0.1 * joint_error_0);
  CHECK(rig->state.action == filled<double, 7>(0.0));  // no action during warm-up
}

TEST_CASE_TEMPLATE("MAIF imagine: goal terms alone drive g_q(z) to the goal, no torque (both architectures)", M,
                   MvaeModel, PaperModel) {
  MaifParameters<float, M> p;
  p.z_rate = 20;
  auto rig = std::make_unique<Rig<float, M>>(p, panda_joint_limits<float>());
  const auto z_goal = seeded_latent<float, M>(0.4, 0.5);
  JointVector<float, 7> q_goal{};
  decode<float, M>(z_goal, q_goal, rig->goal_image);
  const auto z0 = nearby(z_goal);
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), JointSensors<float, 7>{}).fault());
  const MaifGoal<float, 7> goal{q_goal, rig->goal_image.data()};
  const auto first = rig->maif.imagine(rig->state, rig->ws, goal);
  MaifOutput<float, M> last = first;
  for (int i = 0; i < 400; ++i) last = rig->maif.imagine(rig->state, rig->ws, goal);
  MESSAGE("imagined joint goal error " << distance(first.mu, q_goal) << " -> " << distance(last.mu, q_goal)
                                       << " rad, image goal error " << first.goal_image_error << " -> "
                                       << last.goal_image_error);
  CHECK(distance(last.mu, q_goal) < 0.1 * distance(first.mu, q_goal));
  CHECK(last.goal_image_error < first.goal_image_error);
  CHECK(last.torque == filled<float, 7>(0.0f));
  CHECK(rig->state.action == filled<float, 7>(0.0f));
}

TEST_CASE("MAIF visual period: the image terms run every N-th step and only with an image or goal image") {
  using M = PaperModel;
  MaifParameters<float, M> p;
  p.visual_period = 4;
  auto rig = std::make_unique<Rig<float, M>>(p, panda_joint_limits<float>());
  const auto z0 = seeded_latent<float, M>(0.3, 0.5);
  JointSensors<float, 7> sensors{};
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), sensors).fault());
  const MaifGoal<float, 7> joints_only{filled<float, 7>(0.1f), nullptr};
  std::vector<int> visual_steps;
  for (int k = 0; k < 12; ++k)
    if (rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), joints_only).visual_updated) visual_steps.push_back(k);
  CHECK(visual_steps == std::vector<int>{0, 4, 8});
  for (int k = 0; k < 4; ++k) CHECK(!rig->maif.step(rig->state, rig->ws, sensors, nullptr, joints_only).visual_updated);
  // A frame that only arrives on a non-visual step is not used; the goal image alone runs the decoder.
  const MaifGoal<float, 7> with_image{filled<float, 7>(0.1f), rig->goal_image.data()};
  CHECK(rig->state.step_count % 4 == 0);
  CHECK(rig->state.visual_phase == 0);
  CHECK(rig->maif.step(rig->state, rig->ws, sensors, nullptr, with_image).visual_updated);
  CHECK(!rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), with_image).visual_updated);
}

TEST_CASE("MAIF visual action: d_v is the joint-space pull of the image error, checked by central differences") {
  using M = MvaeModel;
  MaifParameters<double, M> p;
  p.k_v = 0.2;
  p.k_a_v = 3.0;
  p.k_a = 100;
  auto rig = std::make_unique<Rig<double, M, DecoderPath::reference>>(p, wide_limits<double>());
  const auto z0 = seeded_latent<double, M>(0.7, 0.4);
  JointVector<double, 7> q_seen{};
  decode<double, M>(nearby(z0), q_seen, rig->image);  // the camera sees the arm of a nearby z
  JointSensors<double, 7> sensors{};
  decode<double, M>(z0, sensors.q, rig->goal_image);
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), sensors).fault());
  const MaifGoal<double, 7> goal{sensors.q, rig->goal_image.data()};
  const auto out = rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), goal);
  REQUIRE(!out.status.fault());
  // The image term alone ran (no goal image on a frame step with k_a_v > 0): the goal image equals the
  // prediction at z0 anyway, so the decoder's image error against it is 0 either way; what the step
  // used is the sensed image.
  const std::array<double, M::latent_size> dz = rig->ws.dz_visual;
  double dz_norm = 0;
  for (double v : dz) dz_norm += v * v;
  REQUIRE(dz_norm > 0);
  const double h = 1e-4 / std::sqrt(dz_norm);
  std::array<double, M::latent_size> plus = z0, minus = z0;
  for (std::size_t i = 0; i < plus.size(); ++i) plus[i] += h * dz[i], minus[i] -= h * dz[i];
  JointVector<double, 7> q_plus{}, q_minus{};
  std::vector<double> unused;
  decode<double, M>(plus, q_plus, unused);
  decode<double, M>(minus, q_minus, unused);
  double worst = 0, largest = 0;
  for (std::size_t j = 0; j < 7; ++j) {
    const double expected = (q_plus[j] - q_minus[j]) / (2 * h);  // q_std is inside decode()'s rad
    worst = std::max(worst, std::abs(rig->state.visual_error[j] - expected));
    largest = std::max(largest, std::abs(expected));
  }
  CAPTURE(largest);
  REQUIRE(largest > 0);
  CHECK(worst <= 1e-6 * largest);
  // The held d_v enters the action: against k_a_v = 0, the torque differs by dt k_a k_a_v d_v.
  MaifParameters<double, M> paper = p;
  paper.k_a_v = 0;
  auto plain = std::make_unique<Rig<double, M, DecoderPath::reference>>(paper, wide_limits<double>());
  REQUIRE(!plain->maif.reset(plain->state, z0.data(), sensors).fault());
  const auto out_plain = plain->maif.step(plain->state, plain->ws, sensors, rig->image.data(), goal);
  for (std::size_t j = 0; j < 7; ++j) {
    const double expected = p.dt * p.k_a * p.k_a_v * rig->state.visual_error[j];
    CHECK(std::abs(out_plain.torque[j] - out.torque[j] - expected) <=
          1e-12 * (1 + std::abs(out.torque[j])) + 1e-9 * std::abs(expected));
  }
}

TEST_CASE("MAIF faults: non-finite sensors, goal or image hold the last torque and commit nothing") {
  using M = PaperModel;
  auto rig = std::make_unique<Rig<float, M>>(MaifParameters<float, M>{}, panda_joint_limits<float>());
  const auto z0 = seeded_latent<float, M>(0.3, 0.5);
  JointSensors<float, 7> sensors{{0.1f, 0.2f, 0.3f, -1, 0, 1, 0}, {}};
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), sensors).fault());
  const MaifGoal<float, 7> goal{filled<float, 7>(0.5f), rig->goal_image.data()};
  for (int k = 0; k < 5; ++k) REQUIRE(!rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), goal).status.fault());
  const MaifState<float, M> before = rig->state;

  JointSensors<float, 7> bad = sensors;
  bad.qdot[3] = std::nanf("");
  auto out = rig->maif.step(rig->state, rig->ws, bad, rig->image.data(), goal);
  CHECK(out.status.non_finite_input);
  CHECK(out.torque == before.safety.last_torque);

  std::vector<float> bad_image = rig->image;
  bad_image[777] = INFINITY;
  out = rig->maif.step(rig->state, rig->ws, sensors, bad_image.data(), goal);
  CHECK(out.status.non_finite_input);
  CHECK(out.torque == before.safety.last_torque);

  MaifGoal<float, 7> bad_goal = goal;
  bad_goal.q[0] = std::nanf("");
  CHECK(rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), bad_goal).status.non_finite_input);
  CHECK(rig->state.z == before.z);
  CHECK(rig->state.mu_prime == before.mu_prime);
  CHECK(rig->state.action == before.action);
  CHECK(rig->state.step_count == before.step_count);

  std::array<float, M::latent_size> bad_z = z0;
  bad_z[5] = std::nanf("");
  CHECK(rig->maif.reset(rig->state, bad_z.data(), sensors).non_finite_input);
}

TEST_CASE("MAIF parameters: every unusable value is rejected with a reason") {
  using M = PaperModel;
  const MaifParameters<float, M> good;
  CHECK(parameters_error(good) == nullptr);
  auto bad = [&](auto change) {
    MaifParameters<float, M> p = good;
    change(p);
    return parameters_error(p) != nullptr;
  };
  CHECK(bad([](auto& p) { p.var_q[2] = 0; }));
  CHECK(bad([](auto& p) { p.var_muprime[6] = -1; }));
  CHECK(bad([](auto& p) { p.k_v = -0.1f; }));
  CHECK(bad([](auto& p) { p.z_rate = 0; }));
  CHECK(bad([](auto& p) { p.dt = std::nanf(""); }));
  CHECK(bad([](auto& p) { p.visual_period = 0; }));
  CHECK(bad([](auto& p) { p.visual_mask_scale = 0; }));
  CHECK(!bad([](auto& p) { p.k_v = 0; }));  // proprioception only is allowed
}

TEST_CASE_TEMPLATE("MAIF step, imagine and warm-up allocate nothing (both architectures)", M, MvaeModel, PaperModel) {
  auto rig = std::make_unique<Rig<float, M>>(MaifParameters<float, M>{}, panda_joint_limits<float>());
  const auto z0 = seeded_latent<float, M>(0.3, 0.5);
  JointSensors<float, 7> sensors{};
  const MaifGoal<float, 7> goal{filled<float, 7>(0.2f), rig->goal_image.data()};
  REQUIRE(!rig->maif.reset(rig->state, z0.data(), sensors).fault());
  maif::test::AllocationCounter counter;
  rig->maif.warm_up(rig->state, rig->ws, sensors, rig->image.data(), 3);
  for (int k = 0; k < 5; ++k) rig->maif.step(rig->state, rig->ws, sensors, rig->image.data(), goal);
  rig->maif.imagine(rig->state, rig->ws, goal);
  CHECK(counter.count() == 0);
}

TEST_CASE("MAIF fast path and reference path give the same steps (float, mvae128)") {
  using M = MvaeModel;
  MaifParameters<float, M> p;
  auto fast = std::make_unique<Rig<float, M, DecoderPath::fast>>(p, panda_joint_limits<float>());
  auto ref = std::make_unique<Rig<float, M, DecoderPath::reference>>(p, panda_joint_limits<float>());
  const auto z0 = seeded_latent<float, M>(0.3, 0.5);
  JointSensors<float, 7> sensors{{0.2f, -0.1f, 0, -1.2f, 0, 1, 0}, {}};
  for (std::size_t i = 0; i < M::image_size; ++i) fast->image[i] = ref->image[i] = 0.3f + 0.2f * std::sin(0.01f * i);
  fast->maif.reset(fast->state, z0.data(), sensors);
  ref->maif.reset(ref->state, z0.data(), sensors);
  const MaifGoal<float, 7> gf{filled<float, 7>(0.3f), fast->goal_image.data()}, gr{filled<float, 7>(0.3f), ref->goal_image.data()};
  for (int k = 0; k < 5; ++k) {
    const auto a = fast->maif.step(fast->state, fast->ws, sensors, fast->image.data(), gf);
    const auto b = ref->maif.step(ref->state, ref->ws, sensors, ref->image.data(), gr);
    for (std::size_t j = 0; j < 7; ++j) CHECK(a.torque[j] == doctest::Approx(b.torque[j]).epsilon(1e-4));
    CHECK(a.free_energy == doctest::Approx(b.free_energy).epsilon(1e-4));
  }
  double worst = 0;
  for (std::size_t i = 0; i < M::latent_size; ++i) worst = std::fmax(worst, std::fabs(double(fast->state.z[i]) - ref->state.z[i]));
  CHECK(worst < 1e-4);
}

namespace {

// A decoupled 7-joint toy plant, I qdd = tau - d qdot, semi-implicit Euler at the control period,
// without a camera (no sensed image; the visual goal term runs every 10th step). It starts at
// g_q(z0) and the goal is g_q, g_v of a nearby latent, so the random decoders can represent both.
template <class Model, class T>
std::vector<std::array<double, 7>> closed_loop_torques(double seconds, double& final_goal_error) {
  MaifParameters<T, Model> p;
  p.visual_period = 10;
  auto rig = std::make_unique<Rig<T, Model>>(p, panda_joint_limits<T>());
  const auto z0 = seeded_latent<double, Model>(0.3, 0.5);
  maif::test::ToyJoints plant;
  JointVector<double, 7> q_goal{};
  std::vector<double> start_image, goal_image;
  decode<double, Model>(z0, plant.q, start_image);
  decode<double, Model>(nearby(z0), q_goal, goal_image);
  for (std::size_t i = 0; i < Model::image_size; ++i) rig->goal_image[i] = T(goal_image[i]);
  auto sensors = [&] { return plant.sensors<T>(); };
  std::array<T, Model::latent_size> z0_t{};
  for (std::size_t i = 0; i < z0.size(); ++i) z0_t[i] = T(z0[i]);
  rig->maif.reset(rig->state, z0_t.data(), sensors());
  rig->maif.warm_up(rig->state, rig->ws, sensors(), nullptr, 30);
  MaifGoal<T, 7> goal{{}, rig->goal_image.data()};
  for (std::size_t j = 0; j < 7; ++j) goal.q[j] = T(q_goal[j]);
  std::vector<std::array<double, 7>> torques;
  const int steps = static_cast<int>(seconds / 0.001);
  for (int k = 0; k < steps; ++k) {
    const auto out = rig->maif.step(rig->state, rig->ws, sensors(), nullptr, goal);
    const std::array<double, 7> tau = plant.advance(out.torque);
    torques.push_back(tau);
  }
  final_goal_error = distance(JointVector<double, 7>(plant.q), q_goal);
  return torques;
}

}  // namespace

TEST_CASE("MAIF float and double kernels agree along a 2 s closed loop on a toy plant (paper architecture)") {
  double goal_error_f = 0, goal_error_d = 0;
  const auto f = closed_loop_torques<PaperModel, float>(2.0, goal_error_f);
  const auto d = closed_loop_torques<PaperModel, double>(2.0, goal_error_d);
  double worst = 0, scale = 0;
  for (std::size_t k = 0; k < d.size(); ++k)
    for (std::size_t j = 0; j < 7; ++j) {
      worst = std::fmax(worst, std::fabs(f[k][j] - d[k][j]));
      scale = std::fmax(scale, std::fabs(d[k][j]));
    }
  MESSAGE("largest float/double torque difference over 2 s: " << worst << " N m (largest torque " << scale
                                                               << " N m); joint goal error after 2 s: float "
                                                               << goal_error_f << " rad, double " << goal_error_d << " rad");
  CHECK(scale > 0.1);  // the loop did something
  CHECK(scale < 87);   // and stayed inside the torque limits: not a saturated run-away
  CHECK(worst < 1e-3 * scale);
  // Determinism: the same run again gives the same torques, bit for bit.
  double goal_error_again = 0;
  CHECK(closed_loop_torques<PaperModel, float>(2.0, goal_error_again) == f);
}
