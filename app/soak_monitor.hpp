#pragma once
// The soak's view of a long run (`maif sim --soak-window S`, issue 15): the run cut into windows of S
// simulated seconds across episodes, and per window the controller call's thread-CPU and wall time
// (p50, p99, max), the largest |z| of a latent belief, the largest |torque| command, the non-finite
// steps, and the process's resident memory at the window's end. What a soak must show: no NaN, a
// bounded belief, and neither latency nor memory growing over the run (compare the first and the last
// windows). Timing is reported, never judged here (this machine is shared).
#include <cstddef>
#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace maif::app {

struct SoakWindow {
  double end_s = 0.0;  // simulated time at the window's end, from the run's start
  long steps = 0, controller_calls = 0, non_finite_steps = 0;
  double cpu_p50_us = 0, cpu_p99_us = 0, cpu_max_us = 0;
  double wall_p50_us = 0, wall_p99_us = 0, wall_max_us = 0;
  double latent_max_abs = 0, tau_max_abs_nm = 0;
  long rss_kb = 0;
};

class SoakMonitor : public LoopObserver {
 public:
  // window_s > 0; period_s: the plant period of one step() call. With a csv_path, the CSV is
  // rewritten (atomically) after every window, so a killed soak keeps every finished window.
  SoakMonitor(double window_s, double period_s, std::string csv_path = {});
  void step(const LoopStep& s) override;
  // Closes the last, possibly partial, window.
  void finish();
  const std::vector<SoakWindow>& windows() const { return windows_; }
  // soak.csv: one row per window.
  std::string csv() const;
  // For summary.json: the window length, the count, the first and last windows' p99 thread-CPU and
  // resident memory, and the maxima of |z|, |tau| and the non-finite steps over the run.
  std::string summary_json() const;

 private:
  void close_window();
  long steps_per_window_;
  double period_s_;
  std::string csv_path_;
  long total_steps_ = 0;
  SoakWindow current_;
  std::vector<double> cpu_us_, wall_us_;
  std::vector<SoakWindow> windows_;
};

// The process's resident set size [KiB] (/proc/self/statm), 0 if unreadable.
long resident_kb();

}  // namespace maif::app
