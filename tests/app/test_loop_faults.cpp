// Faults in the loop (`maif sim --fault-*`, app/loop_faults.hpp): each fault visibly acts on the run
// (the trace departs from the fault-free one at the fault's start, not before), nothing turns NaN, and
// the controller still reaches the goal within 1 cm once the fault is over. Bad fault values are one-line
// errors.
#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "run_maif.hpp"

using maif::test::run_maif;
using maif::test::slurp;

namespace {

const std::string goal_task = "--task goal --q-goal 0.5,0.2,0,-1.8,0,2.0,0.5 --goal-time 5 --plots off ";

struct Run {
  nlohmann::json summary;
  std::vector<std::vector<double>> rows;  // trace.csv: t, q1..q7, ...
};

Run sim(const std::string& name, const std::string& args) {
  Run r;
  r.summary = maif::test::run_sim("maif_faults_" + name, goal_task + args);
  std::istringstream trace(slurp(maif::test::scratch_dir("maif_faults_" + name) / "trace.csv"));
  std::string line;
  std::getline(trace, line);  // header
  while (std::getline(trace, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    for (int c = 0; c < 8 && std::getline(cells, cell, ','); ++c) row.push_back(std::stod(cell));
    r.rows.push_back(row);
  }
  return r;
}

// The first time at which the joints of two runs differ, and their largest difference.
struct Departure {
  double first_t_s = -1.0;
  double max_rad = 0.0;
};
Departure departure(const Run& a, const Run& b) {
  Departure d;
  REQUIRE(a.rows.size() == b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k)
    for (std::size_t j = 1; j < 8; ++j) {
      const double diff = std::abs(a.rows[k][j] - b.rows[k][j]);
      if (diff > 0 && d.first_t_s < 0) d.first_t_s = a.rows[k][0];
      if (diff > d.max_rad) d.max_rad = diff;
    }
  return d;
}

void check_sane_and_reached(const Run& r) {
  CHECK(r.summary["nan_steps"] == 0);
  CHECK(r.summary["faults"] == 0);
  CHECK(r.summary["goals"][0]["ee_error_final_m"].get<double>() < 0.01);
}

}  // namespace

TEST_CASE("joint dropout and missed periods: PAIF departs at the fault and still reaches the goal") {
  const Run clean = sim("paif", "--controller paif");
  const Run dropout = sim("paif_dropout", "--controller paif --fault-joint-dropout 1,300");
  const Run missed = sim("paif_missed", "--controller paif --fault-missed-periods 1,50");
  check_sane_and_reached(clean);
  check_sane_and_reached(dropout);
  check_sane_and_reached(missed);
  const Departure d = departure(clean, dropout), m = departure(clean, missed);
  CAPTURE(d.max_rad);
  CAPTURE(m.max_rad);
  CHECK(d.first_t_s > 1.0);
  CHECK(d.first_t_s < 1.01);
  CHECK(d.max_rad > 1e-3);
  CHECK(m.first_t_s > 1.0);
  CHECK(m.first_t_s < 1.01);
  CHECK(m.max_rad > 1e-3);
  CHECK(dropout.summary["config"]["faults"]["joint_dropout"]["periods"] == 300);
}

TEST_CASE("torque saturation the controller does not know about: BPC slows, then reaches the goal") {
  const Run clean = sim("bpc", "--controller bpc");
  const Run saturated = sim("bpc_saturated", "--controller bpc --fault-torque-saturation 0.5,1,0.05");
  check_sane_and_reached(clean);
  check_sane_and_reached(saturated);
  const Departure d = departure(clean, saturated);
  CAPTURE(d.max_rad);
  CHECK(d.first_t_s > 0.5);
  CHECK(d.first_t_s < 0.51);
  CHECK(d.max_rad > 0.01);
}

// A 2 kg payload welded to the flange at 1 s (the Panda's rating is 3 kg), which neither the robot's
// gravity compensation nor any controller models: the integrating action laws (PAIF, MAIF) absorb its
// weight and still reach the goal; BPC, a spring about the goal, ends off it by its stiffness's share of
// the load (measured: PAIF 3.2 mm, MAIF 1.7 mm, BPC 20.2 mm; without the payload 4.2, 1.0, 0.0 mm).
TEST_CASE("a 2 kg payload at 1 s that nothing models: PAIF and MAIF integrate it away, BPC ends off the goal") {
  const Run paif = sim("paif_payload", "--controller paif --fault-payload 1,2");
  const Run maif = sim("maif_payload", "--controller maif --fault-payload 1,2");
  const Run bpc_clean = sim("bpc_clean", "--controller bpc");
  const Run bpc = sim("bpc_payload", "--controller bpc --fault-payload 1,2");
  check_sane_and_reached(paif);
  check_sane_and_reached(maif);
  check_sane_and_reached(bpc_clean);
  CHECK(bpc.summary["nan_steps"] == 0);
  const double bpc_final = bpc.summary["goals"][0]["ee_error_final_m"].get<double>();
  CHECK(bpc_final > 0.01);
  CHECK(bpc_final < 0.05);
  const Departure d = departure(bpc_clean, bpc);
  CHECK(d.first_t_s > 1.0);
  CHECK(d.first_t_s < 1.01);
  CHECK(paif.summary["config"]["faults"]["payload"]["mass_kg"] == 2.0);
}

// The image term pulls the belief towards what the camera shows: a frozen or late frame shows the arm
// where it was, so MAIF (the tuned image weight) may end off the goal by
// up to a few centimetres (measured with the shipped model: README, "Faults in the loop"); bounded, not
// NaN, and the fault-free run still reaches it within 1 cm.
constexpr double camera_fault_bound_m = 0.03;
const std::string maif_seeing = "--controller maif ";

TEST_CASE("a frozen camera: MAIF sees no new frame after the freeze, stays sane, ends within a bound") {
  const Run clean = sim("maif", maif_seeing);
  const Run frozen = sim("maif_frozen", maif_seeing + "--fault-camera-freeze 1");
  check_sane_and_reached(clean);
  CHECK(clean.summary["camera_frames"] == 51);   // 10 Hz over 5 s, the first at t = 0
  CHECK(frozen.summary["camera_frames"] == 10);  // t = 0, 0.1, ..., 0.9 s
  CHECK(frozen.summary["nan_steps"] == 0);
  CHECK(frozen.summary["goals"][0]["ee_error_final_m"].get<double>() < camera_fault_bound_m);
  CHECK(departure(clean, frozen).first_t_s > 1.0);
}

TEST_CASE("frames 200 ms late, a 1 Hz camera: MAIF stays sane and ends within a bound") {
  const Run delayed = sim("maif_delayed", maif_seeing + "--fault-frame-delay 0.2");
  const Run slow = sim("maif_1hz", maif_seeing + "--camera-rate 1");
  CHECK(delayed.summary["camera_frames"] == 51);  // captured as before, delivered later
  CHECK(slow.summary["camera_frames"] == 6);
  for (const Run* r : {&delayed, &slow}) {
    CHECK(r->summary["nan_steps"] == 0);
    CHECK(r->summary["faults"] == 0);
    CHECK(r->summary["goals"][0]["ee_error_final_m"].get<double>() < camera_fault_bound_m);
  }
}

TEST_CASE("bad fault values are one-line errors with a non-zero exit") {
  for (const std::string args : {"--fault-joint-dropout 1", "--fault-joint-dropout -1,10", "--fault-missed-periods 1,0",
                                 "--fault-missed-periods 1,2.5", "--fault-torque-saturation 1,1,1.5",
                                 "--fault-torque-saturation 1,0,0.5", "--fault-torque-saturation nan,1,0.5",
                                 "--fault-camera-freeze -1", "--fault-frame-delay 2",
                                 "--controller paif --camera off --fault-frame-delay 0.1", "--fault-payload 1,0",
                                 "--fault-payload 1,30", "--fault-payload -1,2", "--fault-payload 1"}) {
    const auto r = run_maif("sim --task hold --duration 0.01 --plots off " + args + " --out " +
                            maif::test::scratch_dir("maif_faults_bad").string());
    CAPTURE(args);
    CAPTURE(r.err);
    CHECK(r.exit_code != 0);
    CHECK(r.err.rfind("maif: error: --fault-", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}
