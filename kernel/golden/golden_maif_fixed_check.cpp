#include <cstdio>

#include "golden_maif_fixed.hpp"

namespace maif::golden {
namespace {

constexpr std::size_t image_size = MaifQ16Model::image_size;
constexpr std::size_t latent_size = MaifQ16Model::latent_size;

// Static: the workspace is ~20 KB and the frames 8 KB, too much for a small core's stack.
FixedMaif::State state;
FixedMaif::Workspace workspace;
Q frame[image_size], goal_image[image_size];


}  // namespace

CheckResult check_maif_q16_file(const char* path, StepTimer* timer) {
  CheckResult r;
  if (timer) timer->count = 0;
  GoldenInput golden(path, r);
  if (!golden.is_open()) return r;
  WordReader& in = golden.in();
  std::FILE* const f = golden.file();
  std::uint32_t kind = 0;
  if (!read_preamble(in, path, r, kind)) return r;
  if (kind != static_cast<std::uint32_t>(Controller::maif_q16)) {
    say(r, path, "controller %lu is not the fixed-point MAIF", static_cast<unsigned long>(kind));
    return r;
  }
  char hash[hash_words * 4 + 1] = {};
  if (!read_hash(in, hash)) return golden.truncated();
  if (MaifQ16Model::weights_sha256 != hash) {
    say(r, path, "recorded with another model than the linked fixture32_q16");
    return r;
  }
  std::uint32_t steps = 0, frame_words = 0, warm_up = 0, param_words = 0;
  if (!in.read(steps) || !in.read(frame_words) || !in.read(warm_up) || !in.read(param_words)) return golden.truncated();
  if (param_words != maif_q16_param_words || frame_words != image_size) {
    say(r, path, "%lu parameter words, image size %lu: not this version's MAIF-Q16 layout",
        static_cast<unsigned long>(param_words), static_cast<unsigned long>(frame_words));
    return r;
  }
  if (warm_up > max_warm_up) {
    say(r, path, "%lu warm-up iterations asked for, at most %lu", static_cast<unsigned long>(warm_up),
        static_cast<unsigned long>(max_warm_up));
    return r;
  }
  kernel::MaifParameters<Q, MaifQ16Model> params{};
  kernel::JointLimits<Q, 7> limits{};
  bool ok = read_fixed_params(in, params);
  visit_fixed_fields(limits, [&](Q& q) { ok = ok && read_q(in, q); });
  if (!ok) return golden.truncated();
  const char* refused = limits_error(limits);
  if (!refused && params.pixel_weighting != kernel::PixelWeighting::std_mask &&
      params.pixel_weighting != kernel::PixelWeighting::inverse_variance)
    refused = "unknown pixel weighting";
  if (!refused) refused = kernel::fixed_parameters_error(params);
  if (refused) {
    say(r, path, "the recorded parameters are refused: %s", refused);
    return r;
  }
  const FixedMaif maif(params, limits);
  if (!maif.constants_finite()) {
    say(r, path, "the recorded parameters overflow the fixed-point formats");
    return r;
  }

  kernel::JointSensors<Q, 7> sensors{};
  Q z0[latent_size];
  std::uint32_t start_flag = 0;
  if (!read_vector(in, sensors.q) || !read_vector(in, sensors.qdot) || !read_qs(in, z0, latent_size) ||
      !in.read(start_flag))
    return golden.truncated();
  if (start_flag != 1) {
    say(r, path, "start flag %lu: a MAIF-Q16 trace starts with its warm-up frame", static_cast<unsigned long>(start_flag));
    return r;
  }
  if (!read_qs(in, frame, image_size)) return golden.truncated();
  maif.reset(state, z0, sensors);
  maif.warm_up(state, workspace, sensors, frame, static_cast<int>(warm_up));

  bool have_goal_image = false;
  std::uint32_t fault_steps = 0, visual_steps = 0;
  for (std::uint32_t k = 0; k < steps; ++k) {
    kernel::MaifGoal<Q, 7> goal{};
    std::uint32_t flags = 0;
    if (!read_vector(in, sensors.q) || !read_vector(in, sensors.qdot) || !read_vector(in, goal.q) ||
        !in.read(flags))
      return golden.truncated();
    if (flags & ~known_flags) {
      say(r, path, "step %lu: unknown flag bits 0x%lx", static_cast<unsigned long>(k), static_cast<unsigned long>(flags));
      return r;
    }
    if ((flags & flag_new_frame) && !read_qs(in, frame, image_size)) return golden.truncated();
    if (flags & flag_new_goal_image) {
      if (!read_qs(in, goal_image, image_size)) return golden.truncated();
      have_goal_image = true;
    }
    if ((flags & flag_goal_image) && !have_goal_image) {
      say(r, path, "step %lu: a goal image is passed before any was given", static_cast<unsigned long>(k));
      return r;
    }
    goal.image = (flags & flag_goal_image) ? goal_image : nullptr;
    kernel::JointVector<Q, 7> want_torque{}, want_mu{}, want_mu_prime{};
    std::uint32_t want_fault = 0, want_visual = 0;
    Q want_energy{}, want_image_error{}, want_goal_error{};
    if (!read_vector(in, want_torque) || !in.read(want_fault) || !read_q(in, want_energy) ||
        !read_vector(in, want_mu) || !read_vector(in, want_mu_prime) || !read_q(in, want_image_error) ||
        !read_q(in, want_goal_error) || !in.read(want_visual))
      return golden.truncated();

    const std::uint32_t t0 = timer && timer->now ? timer->now() : 0;
    const FixedMaif::Output out =
        maif.step(state, workspace, sensors, (flags & flag_image) ? frame : nullptr, goal, (flags & flag_new_frame) != 0);
    if (timer && timer->now && timer->count < timer->capacity) timer->durations[timer->count++] = timer->now() - t0;

    const std::uint32_t fault = fixed_fault_word(out.status);
    // The first output that differs, named with both raw values (a message that quoted torque[0] alone
    // read "-7386 recorded, -7386 replayed" when the free energy was what differed).
    bool differs = false;
    char which[32] = "";
    long recorded = 0, replayed = 0;
    const auto compare = [&](const char* name, int index, long want, long got) {
      if (differs || want == got) return;
      differs = true;
      if (index >= 0) std::snprintf(which, sizeof which, "%s[%d]", name, index);
      else std::snprintf(which, sizeof which, "%s", name);
      recorded = want;
      replayed = got;
    };
    compare("fault word", -1, static_cast<long>(want_fault), static_cast<long>(fault));
    for (std::size_t i = 0; i < 7; ++i) compare("torque", int(i), want_torque[i].raw(), out.torque[i].raw());
    compare("free_energy", -1, want_energy.raw(), out.free_energy.raw());
    for (std::size_t i = 0; i < 7; ++i) compare("mu", int(i), want_mu[i].raw(), out.mu[i].raw());
    for (std::size_t i = 0; i < 7; ++i) compare("mu_prime", int(i), want_mu_prime[i].raw(), out.mu_prime[i].raw());
    compare("image_error", -1, want_image_error.raw(), out.image_error.raw());
    compare("goal_image_error", -1, want_goal_error.raw(), out.goal_image_error.raw());
    compare("visual_updated", -1, static_cast<long>(want_visual), out.visual_updated ? 1L : 0L);
    if (differs) {
      say(r, path, "step %lu: the replayed outputs differ from the recorded ones (%s raw %ld recorded, %ld replayed)",
          static_cast<unsigned long>(k), which, recorded, replayed);
      return r;
    }
    fault_steps += (fault & MAIF_FAULT_MASK) ? 1u : 0u;
    visual_steps += out.visual_updated ? 1u : 0u;
    r.steps = k + 1;
  }
  if (const char* bad_end = read_trailer(in, f)) {
    say(r, path, "%s after %lu steps", bad_end, static_cast<unsigned long>(steps));
    return r;
  }
  r.ok = true;
  say(r, path, "MAIF-Q16 fixture32, %lu steps bit-exact (%lu fault steps, %lu visual steps)",
      static_cast<unsigned long>(steps), static_cast<unsigned long>(fault_steps), static_cast<unsigned long>(visual_steps));
  return r;
}

}  // namespace maif::golden
