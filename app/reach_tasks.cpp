#include "reach_tasks.hpp"

#include <stdexcept>

#include "maif/plant/gaussian_noise.hpp"

namespace maif::app {
namespace {
Eigen::VectorXd v7(double a, double b, double c, double d, double e, double f, double g) {
  Eigen::VectorXd v(7);
  v << a, b, c, d, e, f, g;
  return v;
}
}  // namespace

bool JointBox::contains(const Eigen::VectorXd& q) const {
  return q.size() == lower.size() && (q.array() >= lower.array()).all() && (q.array() <= upper.array()).all();
}

Eigen::VectorXd JointBox::sample(double u01[7]) const {
  Eigen::VectorXd q(lower.size());
  for (int i = 0; i < q.size(); ++i) q(i) = lower(i) + u01[i] * (upper(i) - lower(i));
  return q;
}

Eigen::VectorXd home_pose() { return v7(0, 0, 0, -0.0698, 0, 0, 0); }

std::array<Eigen::VectorXd, 3> paper_goals() {
  return {v7(1.0, 0.5, 0.0, -2.0, 0.0, 2.5, 0.0), v7(0.0, 0.2, 0.0, -1.0, 0.0, 1.2, 0.9),
          v7(-1.0, 0.5, 0.0, -1.2, 0.0, 1.6, 0.0)};
}

JointBox reach_box() {
  return {"reach", v7(-1.2, -0.2, -0.5, -2.3, -0.5, 0.0, -0.5), v7(1.2, 0.6, 0.5, -0.0698, 0.5, 2.7, 1.2)};
}

JointBox babbling_box_paper() {
  return {"paper", v7(-1.2, -1.0, -0.5, -1.0, -1.0, 0.0, 1.0), v7(1.2, 1.0, 0.5, -0.05, 1.0, 1.0, 1.0)};
}

const JointBox& joint_box(const std::string& name) {
  static const JointBox reach = reach_box(), paper = babbling_box_paper();
  if (name == "reach") return reach;
  if (name == "paper") return paper;
  throw std::invalid_argument("unknown joint range '" + name + "' (expected reach or paper)");
}

std::vector<Episode> sequence_task(double goal_time_s) {
  const auto g = paper_goals();
  Episode e;
  e.q0 = home_pose();
  const Eigen::VectorXd order[5] = {g[0], g[1], g[2], g[1], g[0]};
  for (int i = 0; i < 5; ++i) e.goals.push_back({i * goal_time_s, order[i]});
  e.duration_s = 5 * goal_time_s;
  return {e};
}

std::vector<Episode> single_goal_task(const Eigen::VectorXd& goal, double goal_time_s) {
  return {Episode{home_pose(), {{0.0, goal}}, goal_time_s}};
}

std::vector<Episode> random_task(int goals, std::uint64_t seed, double goal_time_s) {
  if (goals < 1) throw std::invalid_argument("--goals must be >= 1");
  plant::GaussianNoise rng(seed);
  const JointBox box = reach_box();
  std::vector<Episode> out;
  for (int k = 0; k < goals; ++k) {
    double u[7];
    for (double& x : u) x = rng.uniform01();
    out.push_back(Episode{home_pose(), {{0.0, box.sample(u)}}, goal_time_s});
  }
  return out;
}

}  // namespace maif::app
