// maif-bench --json OUT [--steps N] [--paper-steps N] [--reference-steps N] [--torch-steps N]
//            [--torch-paper-steps N] [--dnnl-steps N] [--dnnl-paper-steps N] [--cpu C]
//
// Step latency of the MAIF kernel (maif/kernel/maif.hpp) on one core, next to PAIF and BPC, and how
// close it comes to this core's floating-point peak:
//   - MAIF, model mvae128 (the trained one if data/weights/mvae128.safetensors existed at configure
//     time, else the seeded random-init fixture: the cost does not depend on the values), 128x128,
//     float, fast path, the image terms on every step (the worst case) and every 10th step (a 100 Hz
//     camera in the 1 kHz loop); the reference path on fewer steps, to show what the fast path gains;
//   - MAIF in fixed point (maif_fixed.hpp: the Q15.16 law, mvae128's int16 decoders), fast and
//     reference integer paths, when the model header carries integer weights (maif-codegen --quantize);
//     with the trained model also its int8 decoders (mvae128_q8), fast path;
//   - MAIF, the paper's architecture, fewer steps (it is ~2x the work);
//   - PAIF and BPC (float), same loop;
//   - if libtorch was found at configure time: both decoders of each architecture in libtorch
//     (torch_decoders.hpp), built from the same architecture description and loaded from the same
//     safetensors files as the generated headers (SHA-256 checked), one intra-op and one inter-op
//     thread, batch 1, timed per call: forward of g_v and g_q with autograd, then one backward pass
//     for dz = d/dz (<w_v, g_v(z)> + <w_q, g_q(z)>), the input-VJP a MAIF step needs. Before any
//     timing, libtorch's outputs and dz at a fixed z must equal the kernel's fast path within 1e-4
//     relative (max |difference| / max |value|), else maif-bench exits with an error. Reported as
//     rows of the same table and as the ratio libtorch / MAIF step per architecture. The BLAS that
//     libtorch's GEMMs run on is found at run time and named (torch_decoders.hpp);
//   - if oneDNN was found at configure time: the same decoders as tuned oneDNN primitives
//     (dnnl_decoders.hpp), one thread, the same check against the kernel before timing, the same rows
//     and ratios (issue 14's anchor);
// Every step is timed alone (steady_clock) while the controller closes the loop around a cheap
// decoupled 7-joint plant cycling through the paper's five goals (4 s each), so the inputs change
// every step; the plant runs outside the timed interval. The camera image is a fixed synthetic frame
// and the goal image another (rendering is not part of the step).
// Multiply-adds per step: both decoders forward + input-VJP (2x the forward count) on a visual step.
// Peak: the best of 20 Eigen float GEMMs (512^3) in the same process, same flags, one thread.
// On a shared machine the wall-clock tail is preemption, so the MAIF rows also report each step's
// thread CPU time (CLOCK_THREAD_CPUTIME_ID, read around the same call): its tail is the kernel's own.
// Percentiles are nearest-rank. Prints a table, writes JSON; never fails on timing.
#include <sched.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "latency_stats.hpp"
#include "maif_timing.hpp"
#ifdef MAIF_BENCH_HAVE_TORCH
#include "torch_decoders.hpp"
#endif
#ifdef MAIF_BENCH_HAVE_DNNL
#include "dnnl_decoders.hpp"
#endif
#if defined(MAIF_BENCH_HAVE_TORCH) || defined(MAIF_BENCH_HAVE_DNNL)
#define MAIF_BENCH_HAVE_ANCHOR 1
#endif

namespace {

using Clock = std::chrono::steady_clock;
using namespace maif::bench;

using Stats = maif::bench::LatencyStats;  // us
Stats summarise(std::vector<double> us) { return Stats::of(std::move(us)); }

#ifdef MAIF_BENCH_HAVE_ANCHOR

// The latent at which an anchor (libtorch, oneDNN) and the kernel are compared and timed, and the
// output cotangents w_v, w_q of the timed input gradient (fixed: the anchors cache nothing between calls).
std::vector<float> seeded_values(std::size_t n, double scale, double rate, double phase) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<float>(scale * std::sin(rate * static_cast<double>(i) + phase));
  return v;
}

struct AnchorInputs {
  std::vector<float> z, image_cotangent, joint_cotangent;
};

AnchorInputs anchor_inputs(const TimedModel& m) {
  return {seeded_values(m.latent_size, 0.3, 0.41, 0.0), seeded_values(m.image_size, 1.0, 0.11, 0.5),
          seeded_values(m.joint_count, 1.0, 0.7, 0.2)};
}

// max |a - reference| / max |reference|
double relative_difference(const float* a, const float* reference, std::size_t n) {
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max(worst, std::fabs(static_cast<double>(a[i]) - static_cast<double>(reference[i])));
    scale = std::max(scale, std::fabs(static_cast<double>(reference[i])));
  }
  return scale > 0 ? worst / scale : worst;
}

struct Agreement {
  double image = 0, joints = 0, input_gradient = 0;  // relative differences to the kernel
};

inline constexpr double anchor_agreement_tolerance = 1e-4;

// An anchor's g_v(z), g_q(z) and input gradient against the kernel's fast path (the timed one) on the
// same weights; throws with a one-line message if any differs by more than the tolerance. Anchor: a
// class with forward(z, image, joints) and forward_and_input_gradient(z, w_v, w_q, dz).
// The kernel's decoders of a timed model (maif_timing.hpp).
using KernelDecoder = KernelDecoding (*)(const float* z, const float* w_v, const float* w_q);

template <class Anchor>
Agreement check_against_kernel(const Anchor& anchor, const char* anchor_name, const TimedModel& model,
                               KernelDecoder kernel) {
  const AnchorInputs in = anchor_inputs(model);
  const KernelDecoding k = kernel(in.z.data(), in.image_cotangent.data(), in.joint_cotangent.data());
  std::vector<float> anchor_image(model.image_size), anchor_joints(model.joint_count), dz_anchor(model.latent_size);
  anchor.forward(in.z.data(), anchor_image.data(), anchor_joints.data());
  Agreement a;
  a.image = relative_difference(anchor_image.data(), k.image.data(), model.image_size);
  a.joints = relative_difference(anchor_joints.data(), k.joints.data(), model.joint_count);
  anchor.forward_and_input_gradient(in.z.data(), in.image_cotangent.data(), in.joint_cotangent.data(),
                                    dz_anchor.data());
  a.input_gradient = relative_difference(dz_anchor.data(), k.dz.data(), model.latent_size);

  const std::pair<const char*, double> checks[] = {
      {"visual decoder output", a.image}, {"joint decoder output", a.joints}, {"input gradient", a.input_gradient}};
  for (const auto& [what, difference] : checks)
    if (!(difference <= anchor_agreement_tolerance)) {
      char line[256];
      std::snprintf(line, sizeof line, "%s and the MAIF kernel disagree on %s, %s: %.3g relative (limit %.0e)",
                    anchor_name, model.name.c_str(), what, difference, anchor_agreement_tolerance);
      throw std::runtime_error(line);
    }
  return a;
}

template <class Anchor>
std::unique_ptr<Anchor> make_anchor(const TimedModel& model, const std::string& weights_path) {
  maif::nets::Architecture arch;
  if (!maif::nets::find_architecture(model.architecture, arch))
    throw std::runtime_error("no architecture named " + model.architecture);
  return std::make_unique<Anchor>(arch, weights_path, model.weights_sha256);
}

// Per call: wall time (steady_clock) and thread CPU time of an anchor's forward + input gradient.
template <class Anchor>
StepTimes time_anchor(const Anchor& anchor, const TimedModel& model, int steps, double& checksum) {
  const AnchorInputs in = anchor_inputs(model);
  std::vector<float> dz(model.latent_size);
  StepTimes times;
  times.wall_us.reserve(static_cast<std::size_t>(steps));
  const int warmup = std::min(steps / 10, 100);
  for (int k = -warmup; k < steps; ++k) {
    const double c0 = thread_cpu_us();
    const auto t0 = Clock::now();
    anchor.forward_and_input_gradient(in.z.data(), in.image_cotangent.data(), in.joint_cotangent.data(), dz.data());
    const auto t1 = Clock::now();
    const double c1 = thread_cpu_us();
    if (k >= 0) {
      times.wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      times.cpu_us.push_back(c1 - c0);
    }
    checksum += static_cast<double>(dz[0]) * 1e-9;
  }
  return times;
}

// One anchor's run on one architecture, next to the MAIF row it is compared with.
struct AnchorComparison {
  std::string anchor, model;
  std::size_t anchor_row = 0, maif_row = 0;
  Agreement agreement;
};

#endif  // MAIF_BENCH_HAVE_ANCHOR

double gemm_peak_gflops(double& checksum) {
  constexpr int n = 512;
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  double best = 0;
  for (int r = 0; r < 20; ++r) {
    const auto t0 = Clock::now();
    c.noalias() = a * b;
    const auto t1 = Clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    best = std::max(best, 2.0 * n * n * n / s / 1e9);
    checksum += static_cast<double>(c(r, r));
  }
  return best;
}

struct Row {
  std::string name, model, path;
  int visual_period = 0;
  std::uint64_t multiply_adds = 0;  // per step on a visual step
  Stats stats;
  double gflops_p50 = 0;  // 2 * multiply-adds / p50; 0 where not meaningful
  bool has_cpu = false;
  Stats cpu;  // thread CPU time per step (MAIF rows)
  std::uint64_t faults = 0;  // timed steps that faulted (MAIF rows)
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"maif-bench: MAIF step latency (mvae128, paper) next to PAIF, BPC, libtorch and oneDNN, one core"};
  std::string json_path;
  int steps = 100000, paper_steps = 5000, reference_steps = 100, q16_steps = 5000;
  int torch_steps = 3000, torch_paper_steps = 1000, dnnl_steps = 20000, dnnl_paper_steps = 20000;
  int cpu = -2;
  app.add_option("--json", json_path, "write the results as JSON to this file")->required();
  app.add_option("--steps", steps, "timed steps for MAIF mvae128 (fast path), PAIF and BPC")->check(CLI::Range(100, 100000000));
  app.add_option("--paper-steps", paper_steps, "timed steps for MAIF with the paper's architecture")->check(CLI::Range(10, 100000000));
  app.add_option("--q16-steps", q16_steps,
                 "timed steps for the fixed-point MAIF (Q15.16; int16 and, with the trained model, int8 decoders; fast path)")
      ->check(CLI::Range(10, 100000000));
  app.add_option("--reference-steps", reference_steps, "timed steps for the reference path")->check(CLI::Range(10, 100000000));
  app.add_option("--torch-steps", torch_steps, "timed calls for libtorch mvae128 (builds with libtorch only)")
      ->check(CLI::Range(10, 100000000));
  app.add_option("--torch-paper-steps", torch_paper_steps,
                 "timed calls for libtorch with the paper's architecture (builds with libtorch only)")
      ->check(CLI::Range(10, 100000000));
  app.add_option("--dnnl-steps", dnnl_steps, "timed calls for oneDNN mvae128 (builds with oneDNN only)")
      ->check(CLI::Range(10, 100000000));
  app.add_option("--dnnl-paper-steps", dnnl_paper_steps,
                 "timed calls for oneDNN with the paper's architecture (builds with oneDNN only)")
      ->check(CLI::Range(10, 100000000));
  app.add_option("--cpu", cpu, "pin to this CPU (default: the one we start on; -1: do not pin)");
  CLI11_PARSE(app, argc, argv);
  if (!maif::bench::pin_to_cpu(cpu, "maif-bench")) return 1;
  Eigen::setNbThreads(1);

  const TimedModel mv = mvae128_model(), pa = paper_model();
  // Before any timing: each anchor on one thread, both architectures loaded and checked against the kernel.
#ifdef MAIF_BENCH_HAVE_TORCH
  std::unique_ptr<maif::bench::TorchDecoders> torch_mv, torch_pa;
  Agreement torch_agreement_mv, torch_agreement_pa;
#else
  (void)torch_steps;
  (void)torch_paper_steps;
#endif
#ifdef MAIF_BENCH_HAVE_DNNL
  std::unique_ptr<maif::bench::DnnlDecoders> dnnl_mv, dnnl_pa;
  Agreement dnnl_agreement_mv, dnnl_agreement_pa;
#else
  (void)dnnl_steps;
  (void)dnnl_paper_steps;
#endif
  try {
#ifdef MAIF_BENCH_HAVE_TORCH
    maif::bench::use_one_torch_thread();
    torch_mv = make_anchor<maif::bench::TorchDecoders>(mv, MAIF_BENCH_MVAE128_WEIGHTS);
    torch_pa = make_anchor<maif::bench::TorchDecoders>(pa, MAIF_BENCH_PAPER_WEIGHTS);
    torch_agreement_mv = check_against_kernel(*torch_mv, "libtorch", mv, decode_mvae128);
    torch_agreement_pa = check_against_kernel(*torch_pa, "libtorch", pa, decode_paper);
#endif
#ifdef MAIF_BENCH_HAVE_DNNL
    dnnl_mv = make_anchor<maif::bench::DnnlDecoders>(mv, MAIF_BENCH_MVAE128_WEIGHTS);
    dnnl_pa = make_anchor<maif::bench::DnnlDecoders>(pa, MAIF_BENCH_PAPER_WEIGHTS);
    dnnl_agreement_mv = check_against_kernel(*dnnl_mv, "oneDNN", mv, decode_mvae128);
    dnnl_agreement_pa = check_against_kernel(*dnnl_pa, "oneDNN", pa, decode_paper);
#endif
  } catch (const std::exception& e) {
    std::fprintf(stderr, "maif-bench: error: %s\n", e.what());
    return 1;
  }
  double checksum = 0;
  const double peak = gemm_peak_gflops(checksum);

  const std::uint64_t mv_macs = mv.multiply_adds, pa_macs = pa.multiply_adds;
  std::vector<Row> rows;
  auto add = [&](std::string name, std::string model, std::string path, int period, std::uint64_t macs,
                 const StepTimes& times) {
    Row r{std::move(name), std::move(model), std::move(path), period, macs, summarise(times.wall_us), 0, false, {},
          times.faults};
    if (period == 1) r.gflops_p50 = 2.0 * static_cast<double>(macs) / (r.stats.p50 * 1e3);
    if (!times.cpu_us.empty()) {
      r.has_cpu = true;
      r.cpu = summarise(times.cpu_us);
    }
    rows.push_back(r);
  };
  [[maybe_unused]] const std::size_t maif_mv_row = rows.size();  // the MAIF steps the anchors are compared with
  using enum TimedScalar;
  using enum TimedPath;
  add("maif", mv.name, "fast", 1, mv_macs, time_mvae128(float32, fast, steps, 1, checksum));
  add("maif", mv.name, "fast", 10, mv_macs, time_mvae128(float32, fast, steps, 10, checksum));
  add("maif", mv.name, "reference", 1, mv_macs, time_mvae128(float32, reference, reference_steps, 1, checksum));
  // The fixed-point step (Q15.16 law, int16 decoders) where the model carries integer weights.
  [[maybe_unused]] std::size_t maif_q16_row = 0, maif_q8_row = 0;
  if (mv.has_int16) {
    maif_q16_row = rows.size();
    add("maif-q16", mv.name, "int16 fast", 1, mv_macs, time_mvae128(q15_16_int16, fast, q16_steps, 1, checksum));
    add("maif-q16", mv.name, "int16 fast", 10, mv_macs, time_mvae128(q15_16_int16, fast, q16_steps, 10, checksum));
    add("maif-q16", mv.name, "int16 ref", 1, mv_macs,
        time_mvae128(q15_16_int16, reference, std::max(10, reference_steps / 2), 1, checksum));
  }
  if (mv.has_int8) {
    maif_q8_row = rows.size();
    add("maif-q8", mv.name, "int8 fast", 1, mv_macs, time_mvae128(q15_16_int8, fast, q16_steps, 1, checksum));
    add("maif-q8", mv.name, "int8 fast", 10, mv_macs, time_mvae128(q15_16_int8, fast, q16_steps, 10, checksum));
  }
  [[maybe_unused]] const std::size_t maif_pa_row = rows.size();
  add("maif", pa.name, "fast", 1, pa_macs, time_paper(fast, paper_steps, 1, checksum));
  add("maif", pa.name, "reference", 1, pa_macs, time_paper(reference, std::max(10, reference_steps / 2), 1, checksum));
#ifdef MAIF_BENCH_HAVE_ANCHOR
  std::vector<AnchorComparison> comparisons;
  auto add_anchor = [&](const std::string& anchor, const std::string& model, std::size_t maif_row, const Agreement& a,
                        const std::string& path, std::uint64_t macs, const StepTimes& times) {
    comparisons.push_back({anchor, model, rows.size(), maif_row, a});
    add(anchor, model, path, 1, macs, times);
  };
#endif
#ifdef MAIF_BENCH_HAVE_TORCH
  const std::string torch_name = "libtorch " + maif::bench::torch_version();
  add_anchor(torch_name, mv.name, maif_mv_row, torch_agreement_mv, "autograd", mv_macs,
             time_anchor(*torch_mv, mv, torch_steps, checksum));
  add_anchor(torch_name, pa.name, maif_pa_row, torch_agreement_pa, "autograd", pa_macs,
             time_anchor(*torch_pa, pa, torch_paper_steps, checksum));
#endif
#ifdef MAIF_BENCH_HAVE_DNNL
  const std::string dnnl_name = "oneDNN";
  add_anchor(dnnl_name, mv.name, maif_mv_row, dnnl_agreement_mv, "primitives", mv_macs,
             time_anchor(*dnnl_mv, mv, dnnl_steps, checksum));
  add_anchor(dnnl_name, pa.name, maif_pa_row, dnnl_agreement_pa, "primitives", pa_macs,
             time_anchor(*dnnl_pa, pa, dnnl_paper_steps, checksum));
#endif
  add("paif", "-", "-", 0, 0, time_paif(steps, checksum));
  add("bpc", "-", "-", 0, 0, time_bpc(steps, checksum));

  // The FLOP-bound limit of a step: its multiply-adds at the GEMM peak.
  auto flop_bound_us = [&](std::uint64_t macs) { return 2.0 * static_cast<double>(macs) / (peak * 1e3); };

  std::printf("maif-bench: CPU %d, one thread, steady_clock per step, nearest-rank percentiles, float\n", cpu);
  std::printf("peak (best Eigen float GEMM 512^3, same flags): %.1f GFLOP/s; FLOP-bound limit of a step: %.1f us (%s), "
              "%.1f us (%s)\n", peak, flop_bound_us(mv_macs), mv.name.c_str(), flop_bound_us(pa_macs),
              pa.name.c_str());
  std::printf("%-14s %-15s %-10s %6s %8s %9s %9s %9s %9s %9s %8s %8s\n", "ctrl", "model", "path", "vis/N", "steps",
              "p50 us", "p99 us", "p99.9 us", "max us", "MMAC/st", "GFLOP/s", "of peak");
  for (const Row& r : rows) {
    std::printf("%-14s %-15s %-10s %6d %8zu %9.2f %9.2f %9.2f %9.2f %9.2f %8.1f %7.1f%%\n", r.name.c_str(),
                r.model.c_str(), r.path.c_str(), r.visual_period, r.stats.count, r.stats.p50, r.stats.p99, r.stats.p999,
                r.stats.max, static_cast<double>(r.multiply_adds) / 1e6, r.gflops_p50, 100.0 * r.gflops_p50 / peak);
  }
  std::printf("\nthread CPU time per step (preemption excluded):\n");
  std::printf("%-14s %-15s %-10s %6s %9s %9s %9s %9s\n", "ctrl", "model", "path", "vis/N", "p50 us", "p99 us",
              "p99.9 us", "max us");
  for (const Row& r : rows)
    if (r.has_cpu)
      std::printf("%-14s %-15s %-10s %6d %9.2f %9.2f %9.2f %9.2f\n", r.name.c_str(), r.model.c_str(), r.path.c_str(),
                  r.visual_period, r.cpu.p50, r.cpu.p99, r.cpu.p999, r.cpu.max);
#ifdef MAIF_BENCH_HAVE_TORCH
  std::printf("\nlibtorch %s, %d intra-op thread, 1 inter-op thread, batch 1, same weights; BLAS: %s\n",
              maif::bench::torch_version().c_str(), maif::bench::torch_intra_op_threads(),
              maif::bench::torch_blas().c_str());
#else
  std::printf("\nlibtorch not found at configure time: no libtorch comparison.\n");
#endif
#ifdef MAIF_BENCH_HAVE_DNNL
  std::printf("oneDNN %s, one thread, batch 1, same weights; %s (mvae128), %s (paper)\n",
              maif::bench::dnnl_version().c_str(), dnnl_mv->tuning().c_str(), dnnl_pa->tuning().c_str());
#else
  std::printf("oneDNN not found at configure time: no oneDNN comparison.\n");
#endif
#ifdef MAIF_BENCH_HAVE_ANCHOR
  std::printf("\nanchor / MAIF step (the anchor runs only the decoders' forward + input gradient; MAIF the whole step):\n");
  std::printf("%-14s %-15s %9s %9s %11s %11s %11s   %s\n", "anchor", "model", "wall p50", "wall p99.9", "CPU p50",
              "CPU p99.9", "agreement (relative: image, joints, dz)", "");
  for (const AnchorComparison& c : comparisons) {
    const Row& a = rows[c.anchor_row];
    const Row& m = rows[c.maif_row];
    std::printf("%-14s %-15s %8.2fx %9.2fx %10.2fx %10.2fx   %.1e, %.1e, %.1e\n", c.anchor.c_str(), c.model.c_str(),
                a.stats.p50 / m.stats.p50, a.stats.p999 / m.stats.p999, a.cpu.p50 / m.cpu.p50, a.cpu.p999 / m.cpu.p999,
                c.agreement.image, c.agreement.joints, c.agreement.input_gradient);
  }
  std::printf("targets (issue 14, thread CPU): MAIF step >= 1.5x faster than oneDNN at p50 and p99.9 on both models.\n");
#endif
  std::printf("targets (issue 14, thread CPU): >= 80 %% of the FLOP-bound limit at p50 (MAIF %s %.0f %%, %s %.0f %%); "
              "%s p99.9 <= 300 us (%.1f us).\n",
              mv.name.c_str(), 100.0 * flop_bound_us(mv_macs) / rows[maif_mv_row].cpu.p50,
              pa.name.c_str(), 100.0 * flop_bound_us(pa_macs) / rows[maif_pa_row].cpu.p50,
              mv.name.c_str(), rows[maif_mv_row].cpu.p999);
  if (mv.has_int16) {
    const Row& f = rows[maif_mv_row];
    const Row& q = rows[maif_q16_row];
    std::printf("fixed point (issue 13, thread CPU): the int16 MAIF step is %.2fx faster than float's fast path at p50 "
                "(target >= 1.5x), %.2fx at p99.9.\n", f.cpu.p50 / q.cpu.p50, f.cpu.p999 / q.cpu.p999);
    if (mv.has_int8) {
      const Row& q8 = rows[maif_q8_row];
      std::printf("fixed point, int8 decoders: %.2fx float's fast path at p50, %.2fx at p99.9 (reported; no target).\n",
                  f.cpu.p50 / q8.cpu.p50, f.cpu.p999 / q8.cpu.p999);
    }
  }
  std::uint64_t all_faults = 0;
  for (const Row& r : rows) all_faults += r.faults;
  std::printf("faulted timed MAIF steps: %llu", static_cast<unsigned long long>(all_faults));
  for (const Row& r : rows)
    if (r.faults > 0) std::printf(" (%s %s %s: %llu)", r.name.c_str(), r.model.c_str(), r.path.c_str(),
                                  static_cast<unsigned long long>(r.faults));
  std::printf("\n");
  std::printf("checksum %.6g\n", checksum);

  nlohmann::ordered_json j;
  j["benchmark"] = "maif-bench";
  j["cpu"] = cpu;
  j["compiler"] = __VERSION__;
  j["percentiles"] = "nearest-rank, one steady_clock sample per step";
  j["inputs"] = "closed loop on a decoupled 7-joint plant, paper's five goals 4 s each, fixed synthetic camera and goal images";
  j["peak_gemm_gflops"] = peak;
  j["flop_bound_limit_us"] = {{mv.name, flop_bound_us(mv_macs)}, {pa.name, flop_bound_us(pa_macs)}};
  j["mvae128_weights"] = mv.weights_file;
  for (const Row& r : rows) {
    nlohmann::ordered_json e;
    e["controller"] = r.name;
    e["model"] = r.model;
    e["path"] = r.path;
    e["visual_period"] = r.visual_period;
    e["steps"] = r.stats.count;
    e["multiply_adds_per_visual_step"] = r.multiply_adds;
    e["p50_us"] = r.stats.p50;
    e["p99_us"] = r.stats.p99;
    e["p99_9_us"] = r.stats.p999;
    e["max_us"] = r.stats.max;
    e["mean_us"] = r.stats.mean;
    e["faulted_steps"] = r.faults;
    if (r.has_cpu)
      e["thread_cpu"] = {{"p50_us", r.cpu.p50}, {"p99_us", r.cpu.p99}, {"p99_9_us", r.cpu.p999}, {"max_us", r.cpu.max}};
    if (r.gflops_p50 > 0) {
      e["gflops_at_p50"] = r.gflops_p50;
      e["fraction_of_peak"] = r.gflops_p50 / peak;
    }
    j["rows"].push_back(e);
  }
#ifdef MAIF_BENCH_HAVE_TORCH
  j["libtorch"]["version"] = maif::bench::torch_version();
  j["libtorch"]["blas"] = maif::bench::torch_blas();
  j["libtorch"]["intra_op_threads"] = maif::bench::torch_intra_op_threads();
  j["libtorch"]["inter_op_threads"] = 1;
  j["libtorch"]["what"] = "batch 1: both decoders forward with autograd + one backward for dz of <w_v,g_v(z)> + <w_q,g_q(z)>";
#else
  j["libtorch"] = nullptr;
#endif
#ifdef MAIF_BENCH_HAVE_DNNL
  j["onednn"]["version"] = maif::bench::dnnl_version();
  j["onednn"]["tuning"] = {{mv.name, dnnl_mv->tuning()}, {pa.name, dnnl_pa->tuning()}};
  j["onednn"]["what"] = "batch 1, one thread: primitives created once, weights reordered once; both decoders forward "
                        "(inner_product / deconvolution + eltwise post-ops) and backward_data + eltwise backward; "
                        "activation reorders included";
#else
  j["onednn"] = nullptr;
#endif
#ifdef MAIF_BENCH_HAVE_ANCHOR
  j["agreement_tolerance"] = anchor_agreement_tolerance;
  for (const AnchorComparison& c : comparisons) {
    const Row& a = rows[c.anchor_row];
    const Row& m = rows[c.maif_row];
    j["comparisons"].push_back(
        {{"anchor", c.anchor},
         {"model", c.model},
         {"anchor_p50_us", a.stats.p50},
         {"maif_step_p50_us", m.stats.p50},
         {"ratio_p50", a.stats.p50 / m.stats.p50},
         {"ratio_p99_9", a.stats.p999 / m.stats.p999},
         {"ratio_thread_cpu_p50", a.cpu.p50 / m.cpu.p50},
         {"ratio_thread_cpu_p99_9", a.cpu.p999 / m.cpu.p999},
         {"agreement_relative", {{"image", c.agreement.image}, {"joints", c.agreement.joints}, {"input_gradient", c.agreement.input_gradient}}}});
  }
#endif
  return maif::bench::write_json(json_path, j, "maif-bench") ? 0 : 1;
}
