#include "golden_fixed_record.hpp"

#include <array>
#include <cstdio>

#include "golden_fixed.hpp"
#include "golden_plant.hpp"

namespace maif::golden {
namespace {

void write_vector(WordWriter& out, const kernel::JointVector<Q, 7>& v) {
  for (const Q& x : v) out.write(static_cast<std::uint32_t>(x.raw()));
}

template <class P>
void write_params(WordWriter& out, P p) {
  visit_fixed_fields(p, [&](auto& q) { out.write(static_cast<std::uint32_t>(q.raw())); },
                     [&](std::int32_t& v) { out.write(static_cast<std::uint32_t>(v)); });
}

}  // namespace

std::string record_fixed_file(const std::string& path, const RecordOptions& o) {
  const bool paif = o.controller == Controller::paif_q16;
  if (!paif && o.controller != Controller::bpc_q16) return "not a fixed-point controller";
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return "cannot write " + tmp;
  WordWriter out(f);
  kernel::PaifParameters<Q, 7> paif_params{};
  kernel::BpcParameters<Q, 7> bpc_params = kernel::libfranka_joint_impedance<Q>();
  bpc_params.goal_time_constant = Q(0.05);  // the filter's path is part of the trace
  kernel::JointLimits<Q, 7> limits = kernel::panda_joint_limits<Q>();

  write_header_start(out, o.controller, nullptr, o.steps, 0, 0);
  out.write(static_cast<std::uint32_t>(paif ? paif_q16_param_words : bpc_q16_param_words));
  if (paif) {
    write_params(out, paif_params);
  } else {
    write_params(out, bpc_params);
  }
  visit_fixed_fields(limits, [&](Q& q) { out.write(static_cast<std::uint32_t>(q.raw())); });

  Rng rng{o.seed};
  Joints plant;
  auto sense = [&]() {
    kernel::JointSensors<Q, 7> s;
    read_noisy(plant, rng, s.q.data(), s.qdot.data());
    return s;
  };
  const FixedPaif paif_controller(paif_params, limits);
  const FixedBpc bpc_controller(bpc_params, limits);
  kernel::PaifState<Q, 7> paif_state{};
  kernel::BpcState<Q, 7> bpc_state{};
  const kernel::JointSensors<Q, 7> initial = sense();
  write_vector(out, initial.q);
  write_vector(out, initial.qdot);
  if (paif) {
    paif_controller.reset(paif_state, initial);
  } else {
    bpc_controller.reset(bpc_state, initial);
  }
  const std::array<std::array<double, 7>, 3> goals = {{{0.5, -0.1, 0.2, -1.6, 0.3, 1.5, 0.6},
                                                       {-0.4, 0.2, -0.2, -2.2, -0.2, 2.1, 1.0},
                                                       {0.1, -0.5, 0.1, -1.8, 0.1, 1.7, 0.7}}};
  const double dt = 0.001;
  for (std::uint32_t k = 0; k < o.steps; ++k) {
    kernel::JointSensors<Q, 7> s = sense();
    kernel::JointVector<Q, 7> goal{};
    for (std::size_t i = 0; i < 7; ++i) goal[i] = Q(goals[(3 * k / o.steps) % 3][i]);
    // Bad samples at fixed fractions of the run: each must hold the last torque and flag a fault.
    if (k == o.steps / 7) s.q[2] = Q::overflow();
    if (k == o.steps / 5) goal[0] = Q(1e9);  // outside Q15.16: the marker
    if (k == o.steps / 4) s.qdot[4] = Q(30000);  // representable; the law overflows
    write_vector(out, s.q);
    write_vector(out, s.qdot);
    write_vector(out, goal);
    out.write(0);  // no frames
    kernel::JointVector<Q, 7> torque{};
    if (paif) {
      const auto r = paif_controller.step(paif_state, s, goal);
      torque = r.torque;
      write_vector(out, r.torque);
      out.write(fixed_fault_word(r.status));
      out.write(static_cast<std::uint32_t>(r.free_energy.raw()));
    } else {
      const auto r = bpc_controller.step(bpc_state, s, goal);
      torque = r.torque;
      write_vector(out, r.torque);
      out.write(fixed_fault_word(r.status));
      out.write(0);
    }
    plant.advance(torque.data(), dt);
  }
  return finish_golden_file(out, f, tmp, path);
}

}  // namespace maif::golden
