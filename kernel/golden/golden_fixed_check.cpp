#include <cstdio>

#include "golden_fixed.hpp"

namespace maif::golden {
bool read_preamble(WordReader& in, const char* path, CheckResult& r, std::uint32_t& kind) {
  std::uint32_t m0 = 0, m1 = 0, version = 0;
  if (!in.read(m0) || !in.read(m1) || !in.read(version) || !in.read(kind)) {
    say(r, path, "truncated: the file ends at word %lu", static_cast<unsigned long>(in.words()));
    return false;
  }
  if (m0 != magic_0 || m1 != magic_1) {
    say(r, path, "not a maif golden file (no MAIFGOLD magic)");
    return false;
  }
  if (version != format_version) {
    say(r, path, "format version %lu, this build reads version %lu", static_cast<unsigned long>(version),
        static_cast<unsigned long>(format_version));
    return false;
  }
  return true;
}

CheckResult check_fixed_file(const char* path, StepTimer* timer) {
  CheckResult r;
  if (timer) timer->count = 0;
  GoldenInput golden(path, r);
  if (!golden.is_open()) return r;
  WordReader& in = golden.in();
  std::FILE* const f = golden.file();
  std::uint32_t kind = 0;
  if (!read_preamble(in, path, r, kind)) return r;
  const bool paif = kind == static_cast<std::uint32_t>(Controller::paif_q16);
  if (!paif && kind != static_cast<std::uint32_t>(Controller::bpc_q16)) {
    say(r, path, "controller %lu is not a fixed-point one", static_cast<unsigned long>(kind));
    return r;
  }
  char hash[hash_words * 4 + 1] = {};  // all zero in PAIF and BPC traces; not checked
  if (!read_hash(in, hash)) return golden.truncated();
  std::uint32_t steps = 0, image_size = 0, warm_up = 0, param_words = 0;
  if (!in.read(steps) || !in.read(image_size) || !in.read(warm_up) || !in.read(param_words)) return golden.truncated();
  if (param_words != (paif ? paif_q16_param_words : bpc_q16_param_words) || image_size != 0 || warm_up != 0) {
    say(r, path, "%lu parameter words, image size %lu: not this version's fixed-point layout",
        static_cast<unsigned long>(param_words), static_cast<unsigned long>(image_size));
    return r;
  }
  kernel::PaifParameters<Q, 7> paif_params{};
  kernel::BpcParameters<Q, 7> bpc_params{};
  kernel::JointLimits<Q, 7> limits{};
  bool ok = paif ? read_fixed_params(in, paif_params) : read_fixed_params(in, bpc_params);
  visit_fixed_fields(limits, [&](Q& q) { ok = ok && read_q(in, q); });
  if (!ok) return golden.truncated();
  const char* refused = limits_error(limits);
  if (!refused) refused = paif ? parameters_error(paif_params) : parameters_error(bpc_params);
  if (refused) {
    say(r, path, "the recorded parameters are refused: %s", refused);
    return r;
  }
  const FixedPaif paif_controller(paif_params, limits);
  const FixedBpc bpc_controller(bpc_params, limits);
  kernel::PaifState<Q, 7> paif_state{};
  kernel::BpcState<Q, 7> bpc_state{};

  kernel::JointSensors<Q, 7> sensors{};
  if (!read_vector(in, sensors.q) || !read_vector(in, sensors.qdot)) return golden.truncated();
  if (paif) {
    paif_controller.reset(paif_state, sensors);
  } else {
    bpc_controller.reset(bpc_state, sensors);
  }
  std::uint32_t fault_steps = 0;
  for (std::uint32_t k = 0; k < steps; ++k) {
    kernel::JointVector<Q, 7> goal{}, want_torque{};
    std::uint32_t flags = 0, want_fault = 0;
    Q want_energy{};
    if (!read_vector(in, sensors.q) || !read_vector(in, sensors.qdot) || !read_vector(in, goal) || !in.read(flags))
      return golden.truncated();
    if (flags != 0) {
      say(r, path, "step %lu: flags 0x%lx in a joint-space trace", static_cast<unsigned long>(k),
          static_cast<unsigned long>(flags));
      return r;
    }
    if (!read_vector(in, want_torque) || !in.read(want_fault) || !read_q(in, want_energy)) return golden.truncated();
    const std::uint32_t t0 = timer && timer->now ? timer->now() : 0;
    kernel::JointVector<Q, 7> torque{};
    std::uint32_t fault = 0;
    Q energy{};
    if (paif) {
      const auto out = paif_controller.step(paif_state, sensors, goal);
      torque = out.torque;
      fault = fixed_fault_word(out.status);
      energy = out.free_energy;
    } else {
      const auto out = bpc_controller.step(bpc_state, sensors, goal);
      torque = out.torque;
      fault = fixed_fault_word(out.status);
    }
    if (timer && timer->now && timer->count < timer->capacity) timer->durations[timer->count++] = timer->now() - t0;
    for (std::size_t i = 0; i < 7; ++i) {
      if (torque[i].raw() != want_torque[i].raw()) {
        say(r, path, "step %lu: torque[%u] recorded raw %ld, replayed %ld", static_cast<unsigned long>(k),
            static_cast<unsigned>(i), static_cast<long>(want_torque[i].raw()), static_cast<long>(torque[i].raw()));
        return r;
      }
    }
    if (fault != want_fault || energy.raw() != want_energy.raw()) {
      say(r, path, "step %lu: fault 0x%lx / F raw %ld recorded, 0x%lx / %ld replayed", static_cast<unsigned long>(k),
          static_cast<unsigned long>(want_fault), static_cast<long>(want_energy.raw()),
          static_cast<unsigned long>(fault), static_cast<long>(energy.raw()));
      return r;
    }
    fault_steps += (fault & MAIF_FAULT_MASK) ? 1u : 0u;
    r.steps = k + 1;
  }
  if (const char* bad_end = read_trailer(in, f)) {
    say(r, path, "%s after %lu steps", bad_end, static_cast<unsigned long>(steps));
    return r;
  }
  r.ok = true;
  say(r, path, "%s-Q16, %lu steps bit-exact (%lu fault steps)", paif ? "PAIF" : "BPC", static_cast<unsigned long>(steps),
      static_cast<unsigned long>(fault_steps));
  return r;
}

}  // namespace maif::golden
