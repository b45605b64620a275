#include "golden_maif_fixed_record.hpp"

#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "golden_maif_fixed.hpp"
#include "golden_plant.hpp"
#include "maif/kernel/encoder.hpp"

namespace maif::golden {
namespace {

constexpr std::size_t image_size = MaifQ16Model::image_size;
constexpr std::size_t latent_size = MaifQ16Model::latent_size;

void write_q(WordWriter& out, const Q& q) { out.write(static_cast<std::uint32_t>(q.raw())); }

void write_vector(WordWriter& out, const kernel::JointVector<Q, 7>& v) {
  for (const Q& x : v) write_q(out, x);
}

void write_frame(WordWriter& out, const std::vector<Q>& frame) {
  for (const Q& x : frame) write_q(out, x);
}

std::vector<Q> to_q(const std::vector<float>& v) {
  std::vector<Q> q(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) q[i] = Q(v[i]);
  return q;
}

// The tuned parameters (what `maif sim --precision q16` runs), with the visual term every second step
// and a larger image weight than the shipped model's, so that the trace exercises the image path.
kernel::MaifParameters<Q, MaifQ16Model> recorded_parameters() {
  auto f = kernel::tuned_parameters<float, MaifQ16Model>(kernel::MaifTuning<float>{}, 0.001f);
  f.k_v = 1e-3f;
  f.visual_period = 2;
  return kernel::fixed_parameters<Q>(f);
}

}  // namespace

std::string record_maif_q16_file(const std::string& path, const RecordOptions& o) {
  if (o.controller != Controller::maif_q16) return "not the fixed-point MAIF";
  const kernel::MaifParameters<Q, MaifQ16Model> params = recorded_parameters();
  kernel::JointLimits<Q, 7> limits = kernel::panda_joint_limits<Q>();
  if (const char* e = kernel::fixed_parameters_error(params)) return std::string("parameters refused: ") + e;
  const auto maif = std::make_unique<FixedMaif>(params, limits);
  if (!maif->constants_finite()) return "the parameters overflow the fixed-point formats";

  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return "cannot write " + tmp;
  WordWriter out(f);
  write_header_start(out, o.controller, std::string(MaifQ16Model::weights_sha256).c_str(), o.steps,
                     static_cast<std::uint32_t>(image_size), o.warm_up);
  out.write(static_cast<std::uint32_t>(maif_q16_param_words));
  auto p = params;
  visit_fixed_fields(p, [&](auto& q) { out.write(static_cast<std::uint32_t>(q.raw())); },
                     [&](std::int32_t& v) { out.write(static_cast<std::uint32_t>(v)); });
  visit_fixed_fields(limits, [&](Q& q) { write_q(out, q); });

  Rng rng{o.seed};
  Joints plant;
  auto sense = [&]() {
    kernel::JointSensors<Q, 7> s;
    read_noisy(plant, rng, s.q.data(), s.qdot.data());
    return s;
  };
  constexpr std::uint32_t h = MaifQ16Model::image_height, w = MaifQ16Model::image_width;
  std::vector<float> frame_f(image_size), goal_f(image_size);
  const kernel::JointSensors<Q, 7> initial = sense();
  render_blob(plant.q, h, w, rng, frame_f);
  std::vector<Q> frame = to_q(frame_f), goal_image(image_size);

  // z0 from the model's float encoders at the measured joints and the first frame (host start-up).
  auto encoder_ws = std::make_unique<kernel::EncoderWorkspace<float, MaifQ16Model>>();
  std::array<float, 7> q0{};
  for (std::size_t i = 0; i < 7; ++i) q0[i] = static_cast<float>(static_cast<double>(initial.q[i]));
  std::array<float, latent_size> z0_f{};
  kernel::encode_latent<float, MaifQ16Model>(q0.data(), frame_f.data(), *encoder_ws, z0_f.data());
  std::array<Q, latent_size> z0{};
  for (std::size_t i = 0; i < latent_size; ++i) z0[i] = Q(z0_f[i]);

  write_vector(out, initial.q);
  write_vector(out, initial.qdot);
  for (const Q& z : z0) write_q(out, z);
  out.write(1);
  write_frame(out, frame);
  auto state = std::make_unique<FixedMaif::State>();
  auto ws = std::make_unique<FixedMaif::Workspace>();
  maif->reset(*state, z0.data(), initial);
  maif->warm_up(*state, *ws, initial, frame.data(), static_cast<int>(o.warm_up));

  const std::array<std::array<double, 7>, 3> goals = {{{0.5, -0.1, 0.2, -1.6, 0.3, 1.5, 0.6},
                                                       {-0.4, 0.2, -0.2, -2.2, -0.2, 2.1, 1.0},
                                                       {0.1, -0.5, 0.1, -1.8, 0.1, 1.7, 0.7}}};
  const double dt = 0.001;
  for (std::uint32_t k = 0; k < o.steps; ++k) {
    kernel::JointSensors<Q, 7> s = sense();
    const std::array<double, 7>& goal_q = goals[(3 * k / o.steps) % 3];
    kernel::MaifGoal<Q, 7> goal{};
    for (std::size_t i = 0; i < 7; ++i) goal.q[i] = Q(goal_q[i]);
    if (k == o.steps / 7) s.q[2] = Q::overflow();
    if (k == o.steps / 5) goal.q[0] = Q(1e9);     // outside Q15.16: the marker
    if (k == o.steps / 4) s.qdot[4] = Q(30000);   // representable; the law overflows
    std::uint32_t flags = flag_image | flag_goal_image;
    if (k % o.frame_period == 0) {
      flags |= flag_new_frame;
      render_blob(plant.q, h, w, rng, frame_f);
      frame = to_q(frame_f);
      if (k == o.frame_period * 3) frame[image_size / 2] = Q::overflow();
    }
    if (k == 0) {
      flags |= flag_new_goal_image;
      render_blob(goal_q, h, w, rng, goal_f);
      goal_image = to_q(goal_f);
    }
    goal.image = goal_image.data();
    write_vector(out, s.q);
    write_vector(out, s.qdot);
    write_vector(out, goal.q);
    out.write(flags);
    if (flags & flag_new_frame) write_frame(out, frame);
    if (flags & flag_new_goal_image) write_frame(out, goal_image);
    const FixedMaif::Output r = maif->step(*state, *ws, s, frame.data(), goal, (flags & flag_new_frame) != 0);
    write_vector(out, r.torque);
    out.write(fixed_fault_word(r.status));
    write_q(out, r.free_energy);
    write_vector(out, r.mu);
    write_vector(out, r.mu_prime);
    write_q(out, r.image_error);
    write_q(out, r.goal_image_error);
    out.write(r.visual_updated ? 1u : 0u);
    std::array<double, 7> torque{};
    for (std::size_t i = 0; i < 7; ++i) torque[i] = static_cast<double>(r.torque[i]);
    plant.advance(torque.data(), dt);
  }
  return finish_golden_file(out, f, tmp, path);
}

}  // namespace maif::golden
