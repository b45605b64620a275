#include "golden_check.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "golden_fixed.hpp"
#include "golden_format.hpp"
#include "golden_params.hpp"

namespace maif::golden {

namespace {

// Carves aligned pieces off the caller's arena.
struct Arena {
  unsigned char* next;
  std::size_t left;
  void* take(std::size_t size, std::size_t align) {
    const std::size_t pad = (align - reinterpret_cast<std::uintptr_t>(next) % align) % align;
    if (pad + size > left) return nullptr;
    void* p = next + pad;
    next += pad + size;
    left -= pad + size;
    return p;
  }
};

struct Expected {
  float torque[MAIF_JOINTS];
  std::uint32_t fault;
  float free_energy;
  float mu[MAIF_JOINTS], mu_prime[MAIF_JOINTS];
  float image_error, goal_image_error;
  std::uint32_t visual_updated;
};

// The comparison of one run: bit for bit (tolerance 0) or within a relative tolerance.
struct Compare {
  float tolerance = 0.0f;
  float worst = 0.0f;
  bool equal(float want, float got) {
    if (float_bits(want) == float_bits(got)) return true;
    if (tolerance <= 0.0f || want != want || got != got) return false;
    const float scale = want < 0 ? (-want > 1 ? -want : 1) : (want > 1 ? want : 1);
    const float d = (want > got ? want - got : got - want) / scale;
    if (d > worst) worst = d;
    return d <= tolerance;
  }
};

// The first output word that differs, as "name[i]" with both bit patterns; false when all agree.
bool differs(Compare& compare, const float* want, const float* got, std::size_t n, const char* name, char* what, std::size_t size) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t a = float_bits(want[i]), b = float_bits(got[i]);
    if (!compare.equal(want[i], got[i])) {
      std::snprintf(what, size, "%s[%u] recorded 0x%08lx, replayed 0x%08lx (%.9g vs %.9g)", name,
                    static_cast<unsigned>(i), static_cast<unsigned long>(a), static_cast<unsigned long>(b),
                    static_cast<double>(want[i]), static_cast<double>(got[i]));
      return true;
    }
  }
  return false;
}

bool differs_word(std::uint32_t want, std::uint32_t got, const char* name, char* what, std::size_t size) {
  if (want == got) return false;
  std::snprintf(what, size, "%s recorded 0x%08lx, replayed 0x%08lx", name, static_cast<unsigned long>(want),
                static_cast<unsigned long>(got));
  return true;
}

const char* kind_name(std::uint32_t c) {
  return c == 1 ? "PAIF" : c == 2 ? "BPC" : c == 3 ? "MAIF" : "?";
}

}  // namespace

CheckResult check_file(const char* path, const maif_model* const* models, std::size_t model_count, void* arena_memory,
                       std::size_t arena_size, float tolerance, StepTimer* timer) {
  CheckResult r;
  if (timer) timer->count = 0;
  Compare compare{tolerance, 0.0f};
  GoldenInput golden(path, r);
  if (!golden.is_open()) return r;
  WordReader& in = golden.in();
  std::FILE* const f = golden.file();
  Arena arena{static_cast<unsigned char*>(arena_memory), arena_size};

  std::uint32_t m0 = 0, m1 = 0, version = 0, kind = 0;
  if (!in.read(m0) || !in.read(m1)) return golden.truncated();
  if (m0 != magic_0 || m1 != magic_1) {
    say(r, path, "not a maif golden file (no MAIFGOLD magic)");
    return r;
  }
  if (!in.read(version)) return golden.truncated();
  if (version != format_version) {
    say(r, path, "format version %lu, this build reads version %lu: re-record it", static_cast<unsigned long>(version),
        static_cast<unsigned long>(format_version));
    return r;
  }
  if (!in.read(kind)) return golden.truncated();
  if (kind == static_cast<std::uint32_t>(Controller::paif_q16) || kind == static_cast<std::uint32_t>(Controller::bpc_q16)) {
    golden.close();  // the fixed-point traces replay through the C++ kernels (golden_fixed.hpp)
    return check_fixed_file(path, timer);
  }
  if (kind == static_cast<std::uint32_t>(Controller::maif_q16)) {
    say(r, path, "a fixed-point MAIF trace: its replay is check_maif_q16_file (golden_maif_fixed.hpp)");
    return r;
  }
  if (kind < 1 || kind > 3) {
    say(r, path, "unknown controller %lu", static_cast<unsigned long>(kind));
    return r;
  }
  char hash[hash_words * 4 + 1] = {};
  if (!read_hash(in, hash)) return golden.truncated();
  std::uint32_t steps = 0, image_size = 0, warm_up = 0, param_words = 0;
  if (!in.read(steps) || !in.read(image_size) || !in.read(warm_up) || !in.read(param_words)) return golden.truncated();

  const maif_model* model = nullptr;
  maif_model_info info{};
  if (kind == 3) {
    // The hash is printed in the refusal below: it must be hex digits, not arbitrary bytes (a newline
    // in it broke the one-line message; found by fuzz_golden).
    for (std::size_t i = 0; i < hash_words * 4; ++i) {
      const char c = hash[i];
      if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) {
        say(r, path, "the model hash is not 64 lower-case hex digits");
        return r;
      }
    }
    for (std::size_t i = 0; i < model_count && !model; ++i) {
      maif_maif_model_info_get(models[i], &info);
      if (std::strncmp(info.weights_sha256, hash, hash_words * 4) == 0) model = models[i];
    }
    if (!model) {
      say(r, path, "recorded with model sha256 %.12s..., which this build does not link: regenerate the model or "
          "re-record", hash);
      return r;
    }
    if (image_size != info.image_height * info.image_width) {
      say(r, path, "image size %lu, the model's is %lu", static_cast<unsigned long>(image_size),
          static_cast<unsigned long>(info.image_height * info.image_width));
      return r;
    }
    // The paper's start-up is 300 iterations and the recorders use 10-20; a header asking for more than
    // max_warm_up is corrupt, and replaying it would run for hours (found by fuzz_golden).
    if (warm_up > max_warm_up) {
      say(r, path, "warm-up of %lu iterations, more than %lu", static_cast<unsigned long>(warm_up),
          static_cast<unsigned long>(max_warm_up));
      return r;
    }
  } else if (image_size != 0 || warm_up != 0) {
    say(r, path, "a %s file with images or warm-up", kind_name(kind));
    return r;
  }

  const std::size_t want_words = kind == 1 ? paif_param_words : kind == 2 ? bpc_param_words : maif_param_words;
  if (param_words != want_words) {
    say(r, path, "%lu parameter words, %s of format version 1 has %lu", static_cast<unsigned long>(param_words),
        kind_name(kind), static_cast<unsigned long>(want_words));
    return r;
  }
  maif_paif_params paif_params{};
  maif_bpc_params bpc_params{};
  maif_maif_params maif_params{};
  maif_limits limits{};
  const bool params_read = kind == 1   ? read_fields(in, paif_params)
                           : kind == 2 ? read_fields(in, bpc_params)
                                       : read_fields(in, maif_params);
  if (!params_read || !read_fields(in, limits)) return golden.truncated();

  maif_sensors initial{};
  if (!in.read_floats(initial.q, MAIF_JOINTS) || !in.read_floats(initial.qdot, MAIF_JOINTS)) return golden.truncated();

  // Controller and frames in the arena.
  float* frame = nullptr;
  float* goal_image = nullptr;
  maif_paif* paif = nullptr;
  maif_bpc* bpc = nullptr;
  maif_maif* maif = nullptr;
  maif_error e = MAIF_OK;
  bool initial_frame = false;
  if (kind == 1) {
    void* m = arena.take(maif_paif_size(), maif_paif_align());
    e = m ? maif_paif_init(m, maif_paif_size(), &paif_params, &limits, &paif) : MAIF_E_SIZE;
    if (e == MAIF_OK) e = maif_paif_reset(paif, &initial);
  } else if (kind == 2) {
    void* m = arena.take(maif_bpc_size(), maif_bpc_align());
    e = m ? maif_bpc_init(m, maif_bpc_size(), &bpc_params, &limits, &bpc) : MAIF_E_SIZE;
    if (e == MAIF_OK) e = maif_bpc_reset(bpc, &initial);
  } else {
    void* m = arena.take(maif_maif_size(model), maif_maif_align(model));
    frame = static_cast<float*>(arena.take(image_size * sizeof(float), alignof(float)));
    goal_image = static_cast<float*>(arena.take(image_size * sizeof(float), alignof(float)));
    if (!m || !frame || !goal_image) {
      say(r, path, "the arena (%lu bytes) is too small for %s with model %s", static_cast<unsigned long>(arena_size),
          kind_name(kind), info.name);
      return r;
    }
    e = maif_maif_init(model, m, maif_maif_size(model), &maif_params, &limits, &maif);
    std::uint32_t has_image = 0;
    if (!in.read(has_image)) return golden.truncated();
    if (has_image > 1) {
      say(r, path, "bad initial-frame flag %lu", static_cast<unsigned long>(has_image));
      return r;
    }
    if (has_image && !in.read_floats(frame, image_size)) return golden.truncated();
    initial_frame = has_image == 1;
    if (e == MAIF_OK) e = maif_maif_reset(maif, &initial, has_image ? frame : nullptr, warm_up);
  }
  if (e != MAIF_OK) {
    say(r, path, "the recorded start is refused: %s", maif_error_string(e));
    return r;
  }

  std::uint32_t fault_steps = 0, visual_steps = 0;
  bool have_frame = initial_frame, have_goal_image = false;  // the initial frame (if any) is the latest one
  char what[200];
  for (std::uint32_t k = 0; k < steps; ++k) {
    maif_sensors s{};
    float goal[MAIF_JOINTS];
    std::uint32_t flags = 0;
    if (!in.read_floats(s.q, MAIF_JOINTS) || !in.read_floats(s.qdot, MAIF_JOINTS) ||
        !in.read_floats(goal, MAIF_JOINTS) || !in.read(flags))
      return golden.truncated();
    if ((flags & ~known_flags) != 0 || (kind != 3 && flags != 0)) {
      say(r, path, "step %lu: bad flags 0x%lx", static_cast<unsigned long>(k), static_cast<unsigned long>(flags));
      return r;
    }
    if (flags & flag_new_frame) {
      if (!in.read_floats(frame, image_size)) return golden.truncated();
      have_frame = true;
    }
    if (flags & flag_new_goal_image) {
      if (!in.read_floats(goal_image, image_size)) return golden.truncated();
      have_goal_image = true;
    }
    if (((flags & flag_image) && !have_frame) || ((flags & flag_goal_image) && !have_goal_image)) {
      say(r, path, "step %lu: uses a frame the file never gave", static_cast<unsigned long>(k));
      return r;
    }
    Expected want{};
    if (!in.read_floats(want.torque, MAIF_JOINTS) || !in.read(want.fault) || !in.read_float(want.free_energy))
      return golden.truncated();
    if (kind == 3 && (!in.read_floats(want.mu, MAIF_JOINTS) || !in.read_floats(want.mu_prime, MAIF_JOINTS) ||
                      !in.read_float(want.image_error) || !in.read_float(want.goal_image_error) ||
                      !in.read(want.visual_updated)))
      return golden.truncated();

    Expected got{};
    const std::uint32_t t0 = timer && timer->now ? timer->now() : 0;
    if (kind == 1 || kind == 2) {
      maif_output o{};
      e = kind == 1 ? maif_paif_step(paif, &s, goal, &o) : maif_bpc_step(bpc, &s, goal, &o);
      std::memcpy(got.torque, o.torque, sizeof got.torque);
      got.fault = o.fault;
      got.free_energy = o.free_energy;
    } else {
      maif_maif_output o{};
      e = maif_maif_step(maif, &s, (flags & flag_image) ? frame : nullptr, goal,
                         (flags & flag_goal_image) ? goal_image : nullptr, (flags & flag_new_frame) ? 1 : 0, &o);
      std::memcpy(got.torque, o.torque, sizeof got.torque);
      got.fault = o.fault;
      got.free_energy = o.free_energy;
      std::memcpy(got.mu, o.mu, sizeof got.mu);
      std::memcpy(got.mu_prime, o.mu_prime, sizeof got.mu_prime);
      got.image_error = o.image_error;
      got.goal_image_error = o.goal_image_error;
      got.visual_updated = static_cast<std::uint32_t>(o.visual_updated);
    }
    if (timer && timer->now && timer->count < timer->capacity)
      timer->durations[timer->count++] = timer->now() - t0;
    if (e != MAIF_OK) {
      say(r, path, "step %lu: %s", static_cast<unsigned long>(k), maif_error_string(e));
      return r;
    }
    const bool bad =
        differs(compare, want.torque, got.torque, MAIF_JOINTS, "torque", what, sizeof what) ||
        differs_word(tolerance > 0 ? want.fault & MAIF_FAULT_MASK : want.fault,
                     tolerance > 0 ? got.fault & MAIF_FAULT_MASK : got.fault, "fault", what, sizeof what) ||
        differs(compare, &want.free_energy, &got.free_energy, 1, "free_energy", what, sizeof what) ||
        (kind == 3 && (differs(compare, want.mu, got.mu, MAIF_JOINTS, "mu", what, sizeof what) ||
                       differs(compare, want.mu_prime, got.mu_prime, MAIF_JOINTS, "mu_prime", what, sizeof what) ||
                       differs(compare, &want.image_error, &got.image_error, 1, "image_error", what, sizeof what) ||
                       differs(compare, &want.goal_image_error, &got.goal_image_error, 1, "goal_image_error", what,
                               sizeof what) ||
                       differs_word(want.visual_updated, got.visual_updated, "visual_updated", what, sizeof what)));
    fault_steps += (want.fault & MAIF_FAULT_MASK) != 0;
    visual_steps += want.visual_updated != 0;
    if (bad) {
      say(r, path, "%s step %lu: %s", kind_name(kind), static_cast<unsigned long>(k), what);
      r.steps = k;
      return r;
    }
  }
  if (const char* bad_end = read_trailer(in, f)) {
    say(r, path, "%s after %lu steps", bad_end, static_cast<unsigned long>(steps));
    return r;
  }
  r.ok = true;
  r.steps = steps;
  r.worst = compare.worst;
  if (tolerance > 0) {
    say(r, path, "%s%s%s, %lu steps within %.3g (largest relative difference %.3g)", kind_name(kind),
        kind == 3 ? " " : "", kind == 3 ? info.name : "", static_cast<unsigned long>(steps),
        static_cast<double>(tolerance), static_cast<double>(compare.worst));
    return r;
  }
  say(r, path, "%s%s%s, %lu steps bit-exact (%lu fault steps, %lu visual steps)", kind_name(kind),
      kind == 3 ? " " : "", kind == 3 ? info.name : "", static_cast<unsigned long>(steps),
      static_cast<unsigned long>(fault_steps), static_cast<unsigned long>(visual_steps));
  return r;
}

}  // namespace maif::golden
