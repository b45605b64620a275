#include "golden_record.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "golden_params.hpp"
#include "golden_plant.hpp"

namespace maif::golden {
void write_header_start(WordWriter& out, Controller controller, const char* hex, std::uint32_t steps,
                        std::uint32_t image_size, std::uint32_t warm_up) {
  out.write(magic_0);
  out.write(magic_1);
  out.write(format_version);
  out.write(static_cast<std::uint32_t>(controller));
  for (std::size_t i = 0; i < hash_words; ++i) {
    std::uint32_t wd = 0;
    for (int b = 0; b < 4; ++b) {
      const char c = hex ? hex[4 * i + b] : '\0';
      wd |= std::uint32_t(static_cast<unsigned char>(c)) << (8 * b);
    }
    out.write(wd);
  }
  out.write(steps);
  out.write(image_size);
  out.write(warm_up);
}

bool standard_options(const std::string& name, RecordOptions& o) {
  struct Standard {
    const char* name;
    Controller controller;
    std::uint32_t steps, frame_period, warm_up;
    std::uint64_t seed;
  };
  // frame_period and warm_up matter for MAIF only (the others keep RecordOptions' defaults).
  static constexpr Standard standards[] = {
      {"paif", Controller::paif, 1500, 20, 20, 101},
      {"bpc", Controller::bpc, 1500, 20, 20, 102},
      {"paif_q16", Controller::paif_q16, 1500, 20, 20, 104},
      {"bpc_q16", Controller::bpc_q16, 1500, 20, 20, 105},
      {"maif_fixture32", Controller::maif, 400, 20, 20, 103},
      {"maif_mvae128", Controller::maif, 100, 50, 10, 104},
      {"maif_q16", Controller::maif_q16, 400, 20, 20, 106},
  };
  for (const Standard& s : standards) {
    if (name != s.name) continue;
    o = RecordOptions{};
    o.controller = s.controller;
    o.steps = s.steps;
    o.frame_period = s.frame_period;
    o.warm_up = s.warm_up;
    o.seed = s.seed;
    return true;
  }
  return false;
}

std::string record_file(const std::string& path, const RecordOptions& o) {
  const bool is_maif = o.controller == Controller::maif;
  if (is_maif && !o.model) return "MAIF needs a model";
  maif_model_info info{};
  if (is_maif) maif_maif_model_info_get(o.model, &info);
  const std::uint32_t image_size = is_maif ? info.image_height * info.image_width : 0;

  maif_limits limits;
  maif_limits_panda(&limits);
  maif_paif_params paif_params;
  maif_bpc_params bpc_params;
  maif_maif_params maif_params;
  maif_paif_default_params(&paif_params);
  maif_bpc_default_params(&bpc_params);
  if (is_maif) {
    // The fixture exercises everything: the visual term every second step, the visual action; the
    // shipped model runs its tuned set (what maif sim runs), visual term every step.
    if (std::strcmp(info.architecture, "fixture32") == 0) {
      maif_maif_default_params(o.model, &maif_params);
      maif_params.visual_period = 2;
      maif_params.k_a_v = 0.5f;
    } else {
      maif_maif_tuned_params(o.model, &maif_params, 0.001f);
    }
    if (o.maif_params) maif_params = *o.maif_params;
  }
  const float dt = o.controller == Controller::paif ? paif_params.dt
                   : o.controller == Controller::bpc ? bpc_params.dt
                                                     : maif_params.dt;

  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return "cannot write " + tmp;
  WordWriter out(f);
  write_header_start(out, o.controller, is_maif ? info.weights_sha256 : nullptr, o.steps, image_size,
                     is_maif ? o.warm_up : 0);
  if (o.controller == Controller::paif) {
    out.write(static_cast<std::uint32_t>(field_count(paif_params)));
    write_fields(out, paif_params);
  } else if (o.controller == Controller::bpc) {
    out.write(static_cast<std::uint32_t>(field_count(bpc_params)));
    write_fields(out, bpc_params);
  } else {
    out.write(static_cast<std::uint32_t>(field_count(maif_params)));
    write_fields(out, maif_params);
  }
  write_fields(out, limits);

  Rng rng{o.seed};
  Joints plant;
  auto sense = [&]() {
    maif_sensors s;
    read_noisy(plant, rng, s.q, s.qdot);
    return s;
  };
  maif_sensors initial = sense();
  out.write_floats(initial.q, 7);
  out.write_floats(initial.qdot, 7);

  std::vector<unsigned char> block;
  std::vector<float> frame(image_size), goal_image(image_size);
  maif_paif* paif = nullptr;
  maif_bpc* bpc = nullptr;
  maif_maif* maif = nullptr;
  maif_error e = MAIF_OK;
  auto aligned = [&](std::size_t size, std::size_t align) {
    block.assign(size + align, 0);
    const std::size_t pad = (align - reinterpret_cast<std::uintptr_t>(block.data()) % align) % align;
    return static_cast<void*>(block.data() + pad);
  };
  if (o.controller == Controller::paif) {
    e = maif_paif_init(aligned(maif_paif_size(), maif_paif_align()), maif_paif_size(), &paif_params, &limits, &paif);
    if (e == MAIF_OK) e = maif_paif_reset(paif, &initial);
  } else if (o.controller == Controller::bpc) {
    e = maif_bpc_init(aligned(maif_bpc_size(), maif_bpc_align()), maif_bpc_size(), &bpc_params, &limits, &bpc);
    if (e == MAIF_OK) e = maif_bpc_reset(bpc, &initial);
  } else {
    e = maif_maif_init(o.model, aligned(maif_maif_size(o.model), maif_maif_align(o.model)), maif_maif_size(o.model),
                       &maif_params, &limits, &maif);
    render_blob(plant.q, info.image_height, info.image_width, rng, frame);
    out.write(1);
    out.write_floats(frame.data(), image_size);
    if (e == MAIF_OK) e = maif_maif_reset(maif, &initial, frame.data(), o.warm_up);
  }
  if (e != MAIF_OK) {
    std::fclose(f);
    std::remove(tmp.c_str());
    return std::string("the controller refused its start: ") + maif_error_string(e);
  }

  const std::array<std::array<float, 7>, 3> goals = {{{0.5f, -0.1f, 0.2f, -1.6f, 0.3f, 1.5f, 0.6f},
                                                      {-0.4f, 0.2f, -0.2f, -2.2f, -0.2f, 2.1f, 1.0f},
                                                      {0.1f, -0.5f, 0.1f, -1.8f, 0.1f, 1.7f, 0.7f}}};
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t k = 0; k < o.steps; ++k) {
    maif_sensors s = sense();
    std::array<float, 7> goal = goals[(3 * k / o.steps) % 3];
    // Bad samples at fixed fractions of the run: each must hold the last torque and flag a fault.
    if (k == o.steps / 7) s.q[2] = nan;
    if (k == o.steps / 5) goal[0] = inf;
    if (k == o.steps / 4) s.qdot[4] = 1e30f;
    std::uint32_t flags = 0;
    bool bad_frame = false;
    if (is_maif) {
      flags |= flag_image | flag_goal_image;
      if (k % o.frame_period == 0) {
        flags |= flag_new_frame;
        render_blob(plant.q, info.image_height, info.image_width, rng, frame);
        bad_frame = k == o.frame_period * 3;
        if (bad_frame) frame[image_size / 2] = nan;
      }
      if (k == 0) {
        flags |= flag_new_goal_image;
        std::array<double, 7> goal_q{};
        for (std::size_t i = 0; i < 7; ++i) goal_q[i] = goal[i];
        render_blob(goal_q, info.image_height, info.image_width, rng, goal_image);
      }
    }
    out.write_floats(s.q, 7);
    out.write_floats(s.qdot, 7);
    out.write_floats(goal.data(), 7);
    out.write(flags);
    if (flags & flag_new_frame) out.write_floats(frame.data(), image_size);
    if (flags & flag_new_goal_image) out.write_floats(goal_image.data(), image_size);
    float torque[7];
    if (!is_maif) {
      maif_output r{};
      e = o.controller == Controller::paif ? maif_paif_step(paif, &s, goal.data(), &r)
                                           : maif_bpc_step(bpc, &s, goal.data(), &r);
      out.write_floats(r.torque, 7);
      out.write(r.fault);
      out.write_float(r.free_energy);
      std::memcpy(torque, r.torque, sizeof torque);
    } else {
      maif_maif_output r{};
      e = maif_maif_step(maif, &s, frame.data(), goal.data(), goal_image.data(), (flags & flag_new_frame) ? 1 : 0, &r);
      out.write_floats(r.torque, 7);
      out.write(r.fault);
      out.write_float(r.free_energy);
      out.write_floats(r.mu, 7);
      out.write_floats(r.mu_prime, 7);
      out.write_float(r.image_error);
      out.write_float(r.goal_image_error);
      out.write(static_cast<std::uint32_t>(r.visual_updated));
      std::memcpy(torque, r.torque, sizeof torque);
    }
    if (e != MAIF_OK) {
      std::fclose(f);
      std::remove(tmp.c_str());
      return std::string("step failed: ") + maif_error_string(e);
    }
    plant.advance(torque, dt);
  }
  return finish_golden_file(out, f, tmp, path);
}

std::string finish_golden_file(WordWriter& out, std::FILE* f, const std::string& tmp, const std::string& path) {
  out.write(trailer_magic);
  const std::uint32_t crc = out.crc();
  out.write(crc);
  const bool ok = !out.failed() && std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    return "cannot write " + tmp;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return "cannot rename " + tmp + " to " + path;
  }
  return {};
}

}  // namespace maif::golden
