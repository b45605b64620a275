#pragma once
// Figures of a run like the paper's (joint goal errors per joint, end-effector error, torques over
// time, a dashed vertical line at every goal switch; for controllers with a belief also the perception
// error mu - q and the belief-goal error q_d - mu), drawn by gnuplot from the run's trace CSV and
// written as PNG and SVG.
//
// The loop says which columns its trace has through TraceColumns (names as in the CSV header row);
// each figure is drawn only when its columns are named, and a named column missing from the header is
// an error. Joint columns are a prefix plus the joint number 1..joints ("q" -> q1..q7).
//
// Output in out_dir: <figure>.png and <figure>.svg for each figure drawn, and plots.gp, the gnuplot
// script that drew them (gnuplot's messages go to plots.log). Figures: joint_errors (q_d - q),
// ee_error, torques, perception_errors (mu - q), belief_goal_errors (q_d - mu), free_energy.
// The same trace gives the same script and, with the same gnuplot, the same files.
//
// Errors (gnuplot not found, gnuplot failing, unreadable CSV, missing column, nothing to plot) throw
// std::runtime_error with a one-line message.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace maif::app {

struct TraceColumns {
  int joints = 7;
  std::string time = "t";
  std::string joint_angle = "q";  // true joint angles (required)
  std::string joint_goal;         // prefix of the joint-goal columns q_d; empty: no goal columns
  std::string belief;             // prefix of the belief columns mu; empty: the controller has none
  std::string torque = "tau";     // empty: no torque figure
  std::string ee_error;           // single column, m; empty: no EE figure
  std::string free_energy;        // single column (AIF controllers' F); empty: no F figure
};

struct PlotRequest {
  std::filesystem::path trace_csv;
  std::filesystem::path out_dir;
  TraceColumns columns;
  std::vector<double> goal_switch_times_s;  // a vertical line at each
  std::string title;                        // prefix of every figure's title, e.g. "PAIF, sequence"
  std::string gnuplot = "gnuplot";          // executable, looked up on PATH
};

// Draws the figures; returns the image files written (PNG and SVG of each figure).
std::vector<std::filesystem::path> write_plots(const PlotRequest& request);

// One figure of columns of a CSV against column `x` (e.g. the training's loss per epoch):
// out_dir/<name>.png, <name>.svg, the script <name>.gp and gnuplot's messages in <name>.log.
struct LinePlotRequest {
  std::filesystem::path csv;
  std::filesystem::path out_dir;
  std::string name, title, xlabel, ylabel;
  std::string x;                    // column name
  std::vector<std::string> series;  // column names, one line each
  bool log_y = false;
  bool lines = false;  // lines only (long series); default: lines with a point per sample
  // Shaded bands (e.g. a spread around a curve), drawn below the lines: pairs of column names
  // (lower, upper), one legend entry each, titled "<lower>..<upper>".
  std::vector<std::pair<std::string, std::string>> bands = {};
  std::vector<int> band_series = {};  // per band: the index of the series whose colour it takes (or none)
  std::string gnuplot = "gnuplot";
};
std::vector<std::filesystem::path> write_line_plot(const LinePlotRequest& request);

}  // namespace maif::app
