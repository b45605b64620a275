// conv_t_bench --json OUT [--calls N] [--cpu C]
//
// Per-layer latency of the fast path's transposed convolutions (decoder_layers.hpp), forward and
// input-VJP, for every transposed-convolution layer of the paper decoder and of mvae128 (their
// generated headers, random-init weights; the same shapes as the trained models), each timed twice in
// the same run: as the kernel runs it (Winograd F(2x2, 2x2) where winograd_chosen picks it,
// winograd_conv_t.hpp) and on the direct shifted GEMM (the same layer with Winograd opted out), and
// layers the rule leaves direct also on Winograd where their geometry allows. So the choice
// winograd_chosen makes can be checked on any machine. Thread CPU per call (CLOCK_THREAD_CPUTIME_ID:
// preemption excluded) and wall time, p50/p99/p99.9/max by nearest rank. Inputs and cotangents are
// seeded; each layer's two paths are checked against each other (relative 1e-4 of the largest value)
// before timing. Prints a table and writes JSON; never fails on timing.
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "latency_stats.hpp"
#include "maif/kernel/decoder_layers.hpp"
#include "maif/model/mvae128_random.hpp"
#include "maif/model/paper_random.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// The same layer on the direct shifted GEMM, and on Winograd wherever its geometry allows it.
template <class L>
struct Direct : L {
  static constexpr bool winograd = false;
};
template <class L>
struct Forced : L {
  static constexpr bool winograd = true;
};

float seeded(std::uint64_t seed, std::size_t i) {  // in [-1, 1), splitmix64
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + i + 1;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<float>(static_cast<double>(x >> 11) * 0x1.0p-53 * 2.0 - 1.0);
}

struct Timing {
  maif::bench::LatencyStats cpu, wall;
};

struct LayerRow {
  std::string model, layer, shape, path, pass;
  Timing timing;
};

struct Buffers {
  std::vector<float> x, y, d, dx, scratch;
};

template <class L>
Buffers buffers() {
  Buffers b{std::vector<float>(L::desc.in.size()), std::vector<float>(L::desc.out.size()),
            std::vector<float>(L::desc.out.size()), std::vector<float>(L::desc.in.size()),
            std::vector<float>(maif::kernel::fast_scratch_size<L>())};
  for (std::size_t i = 0; i < b.x.size(); ++i) b.x[i] = seeded(1, i);
  for (std::size_t i = 0; i < b.d.size(); ++i) b.d[i] = seeded(2, i);
  return b;
}

template <class F>
Timing time_calls(int calls, F&& call) {
  std::vector<double> cpu(static_cast<std::size_t>(calls)), wall(static_cast<std::size_t>(calls));
  for (int i = 0; i < calls; ++i) {
    const auto w0 = Clock::now();
    const double c0 = thread_cpu_us();
    call();
    const double c1 = thread_cpu_us();
    const auto w1 = Clock::now();
    cpu[static_cast<std::size_t>(i)] = c1 - c0;
    wall[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::micro>(w1 - w0).count();
  }
  return {maif::bench::LatencyStats::of(cpu), maif::bench::LatencyStats::of(wall)};
}

// Largest |a - b| over the largest |b|.
double relative_difference(const std::vector<float>& a, const std::vector<float>& b) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::fmax(diff, std::fabs(double(a[i]) - b[i]));
    scale = std::fmax(scale, std::fabs(double(b[i])));
  }
  return scale > 0 ? diff / scale : diff;
}

// Both paths of layer L: false (and a one-line error) if they disagree.
template <class L>
bool time_layer(const char* model, const char* name, int calls, std::vector<LayerRow>& rows) {
  Buffers as_run = buffers<L>(), direct = buffers<Direct<L>>();
  maif::kernel::layer_forward_fast<float, L>(as_run.x.data(), as_run.y.data(), as_run.scratch.data());
  maif::kernel::layer_forward_fast<float, Direct<L>>(direct.x.data(), direct.y.data(), direct.scratch.data());
  maif::kernel::layer_input_vjp_fast<float, L>(as_run.d.data(), as_run.dx.data(), as_run.scratch.data());
  maif::kernel::layer_input_vjp_fast<float, Direct<L>>(direct.d.data(), direct.dx.data(), direct.scratch.data());
  const double fwd = relative_difference(as_run.y, direct.y), vjp = relative_difference(as_run.dx, direct.dx);
  if (!(fwd <= 1e-4) || !(vjp <= 1e-4)) {
    std::fprintf(stderr, "conv_t_bench: %s %s: the two paths disagree (forward %.3g, input-VJP %.3g relative)\n",
                 model, name, fwd, vjp);
    return false;
  }
  char shape[96];
  std::snprintf(shape, sizeof shape, "%dx%dx%d -> %dx%dx%d", L::desc.in.c, L::desc.in.h, L::desc.in.w, L::desc.out.c,
                L::desc.out.h, L::desc.out.w);
  const std::string chosen = maif::kernel::decoder_detail::winograd_chosen<float, L>() ? "winograd" : "direct";
  const auto add = [&](const char* path, const char* pass, const Timing& t) {
    rows.push_back({model, name, shape, path, pass, t});
  };
  add(("as run: " + chosen).c_str(), "forward", time_calls(calls, [&] {
        maif::kernel::layer_forward_fast<float, L>(as_run.x.data(), as_run.y.data(), as_run.scratch.data());
      }));
  add("direct", "forward", time_calls(calls, [&] {
        maif::kernel::layer_forward_fast<float, Direct<L>>(direct.x.data(), direct.y.data(), direct.scratch.data());
      }));
  add(("as run: " + chosen).c_str(), "input-VJP", time_calls(calls, [&] {
        maif::kernel::layer_input_vjp_fast<float, L>(as_run.d.data(), as_run.dx.data(), as_run.scratch.data());
      }));
  add("direct", "input-VJP", time_calls(calls, [&] {
        maif::kernel::layer_input_vjp_fast<float, Direct<L>>(direct.d.data(), direct.dx.data(), direct.scratch.data());
      }));
  // Winograd on a layer the rule leaves direct (where its geometry allows), to show why it does.
  if constexpr (maif::kernel::decoder_detail::winograd_chosen<float, Forced<L>>() &&
                !maif::kernel::decoder_detail::winograd_chosen<float, L>()) {
    Buffers forced = buffers<Forced<L>>();
    add("winograd (forced)", "forward", time_calls(calls, [&] {
          maif::kernel::layer_forward_fast<float, Forced<L>>(forced.x.data(), forced.y.data(), forced.scratch.data());
        }));
    add("winograd (forced)", "input-VJP", time_calls(calls, [&] {
          maif::kernel::layer_input_vjp_fast<float, Forced<L>>(forced.d.data(), forced.dx.data(), forced.scratch.data());
        }));
    if (!(relative_difference(forced.y, direct.y) <= 1e-4) || !(relative_difference(forced.dx, direct.dx) <= 1e-4)) {
      std::fprintf(stderr, "conv_t_bench: %s %s: forced Winograd disagrees with the direct path\n", model, name);
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"conv_t_bench: the fast path's transposed convolutions, Winograd where chosen against direct, one core"};
  std::string json_path;
  int calls = 2000, cpu = -2;
  app.add_option("--json", json_path, "write the results as JSON to this file")->required();
  app.add_option("--calls", calls, "timed calls per layer, path and pass")->check(CLI::Range(10, 100000000));
  app.add_option("--cpu", cpu, "pin to this CPU (default: the one we start on; -1: do not pin)");
  CLI11_PARSE(app, argc, argv);
  if (!maif::bench::pin_to_cpu(cpu, "conv_t_bench")) return 1;

  using P = maif::model::paper_random;
  using M = maif::model::mvae128_random;
  std::vector<LayerRow> rows;
  const bool ok = time_layer<P::dec_v_1>("paper", "dec_v_1", calls, rows) &&
                  time_layer<P::dec_v_2>("paper", "dec_v_2", calls, rows) &&
                  time_layer<P::dec_v_3>("paper", "dec_v_3", calls, rows) &&
                  time_layer<M::dec_v_1>("mvae128", "dec_v_1", calls, rows) &&
                  time_layer<M::dec_v_2>("mvae128", "dec_v_2", calls, rows) &&
                  time_layer<M::dec_v_3>("mvae128", "dec_v_3", calls, rows) &&
                  time_layer<M::dec_v_4>("mvae128", "dec_v_4", calls, rows);
  if (!ok) return 1;

  std::printf("thread CPU per call (us), %d calls, CPU %d:\n", calls, cpu);
  std::printf("%-8s %-8s %-24s %-20s %-10s %9s %9s %9s %9s %9s\n", "model", "layer", "shape", "path", "pass", "p50",
              "p99", "p99.9", "max", "wall p50");
  nlohmann::ordered_json out;
  out["calls"] = calls;
  out["cpu"] = cpu;
  out["layers"] = nlohmann::ordered_json::array();
  for (const LayerRow& r : rows) {
    std::printf("%-8s %-8s %-24s %-20s %-10s %9.2f %9.2f %9.2f %9.2f %9.2f\n", r.model.c_str(), r.layer.c_str(),
                r.shape.c_str(), r.path.c_str(), r.pass.c_str(), r.timing.cpu.p50, r.timing.cpu.p99, r.timing.cpu.p999,
                r.timing.cpu.max, r.timing.wall.p50);
    out["layers"].push_back({{"model", r.model},
                             {"layer", r.layer},
                             {"shape", r.shape},
                             {"path", r.path},
                             {"pass", r.pass},
                             {"thread_cpu_us", r.timing.cpu.to_json()},
                             {"wall_us", r.timing.wall.to_json()}});
  }
  return maif::bench::write_json(json_path, out, "conv_t_bench") ? 0 : 1;
}
