#include "report_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "maif/atomic_file.hpp"
#include "maif/plant/gray_png.hpp"
#include "plots.hpp"
#include "reach_metrics.hpp"
#include "report_jobs.hpp"
#include "report_store.hpp"

namespace maif::app {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

// ---------------------------------------------------------------- numbers of one run or a set of runs

std::string fmt(const char* format, double x) {
  if (!std::isfinite(x)) return "-";
  char text[64];
  std::snprintf(text, sizeof text, format, x);
  return text;
}

// One sequence-type job's figures.
struct SequenceStats {
  std::vector<double> final_mm, overshoot_mm;
  std::vector<std::optional<double>> settle_s;
  double rmse_m = 0, max_tau = 0, jitter_mm = 0, goal_time_s = 0;
  int reached = 0;
  // Mean settle time with a goal that never settled counted as its whole duration (a lower bound).
  double settle_mean() const {
    if (settle_s.empty()) return NAN;
    double sum = 0;
    for (const auto& s : settle_s) sum += s ? *s : goal_time_s;
    return sum / static_cast<double>(settle_s.size());
  }
  double final_mean() const {
    double sum = 0;
    for (double x : final_mm) sum += x;
    return final_mm.empty() ? NAN : sum / static_cast<double>(final_mm.size());
  }
  int settled() const {
    int n = 0;
    for (const auto& x : settle_s) n += x.has_value();
    return n;
  }
  double overshoot_mean() const {
    double sum = 0;
    for (double x : overshoot_mm) sum += x;
    return overshoot_mm.empty() ? NAN : sum / static_cast<double>(overshoot_mm.size());
  }
};

SequenceStats sequence_stats(const json& r) {
  SequenceStats s;
  for (const auto& g : r["metrics"]["goals"]) {
    const double f = g["ee_error_final_m"].get<double>() * 1000.0;
    s.final_mm.push_back(f);
    if (f < kSettleBandM * 1000.0) ++s.reached;
    s.overshoot_mm.push_back(g["overshoot_m"].get<double>() * 1000.0);
    s.settle_s.push_back(g["settle_time_s"].is_null() ? std::nullopt : std::optional<double>(g["settle_time_s"].get<double>()));
    s.goal_time_s = g["end_s"].get<double>() - g["start_s"].get<double>();
  }
  s.rmse_m = r["metrics"]["ee_rmse_m"].get<double>();
  s.max_tau = r["metrics"]["max_abs_tau_nm"].get<double>();
  // Jitter: the RMS change of the EE error between 10 ms samples, in mm (oscillation and noise show here;
  // a smooth approach of 0.5 m in 2 s gives about 2.5 mm).
  // The steps of the goal itself at a goal switch are left out.
  std::vector<double> starts;
  for (const auto& g : r["metrics"]["goals"]) starts.push_back(g["start_s"].get<double>());
  const auto& rows = r["curves"]["rows"];
  double sq = 0;
  long count = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double t0 = rows[k - 1][0].get<double>(), t1 = rows[k][0].get<double>();
    if (std::any_of(starts.begin(), starts.end(), [&](double st) { return st > t0 && st <= t1 + 1e-9; })) continue;
    const double d = rows[k][1].get<double>() - rows[k - 1][1].get<double>();
    sq += d * d;
    ++count;
  }
  s.jitter_mm = count ? 1000.0 * std::sqrt(sq / static_cast<double>(count)) : 0.0;
  return s;
}

std::string list(const std::vector<double>& v, const char* format) {
  std::string out;
  for (double x : v) {
    if (!out.empty()) out += ' ';
    out += fmt(format, x);
  }
  return out;
}

std::string list(const std::vector<std::optional<double>>& v) {
  std::string out;
  for (const auto& x : v) {
    if (!out.empty()) out += ' ';
    out += x ? fmt("%.2f", *x) : std::string("-");
  }
  return out;
}

// Statistics over a random-goal variant's jobs.
struct RandomStats {
  std::vector<double> t, rmse, std_dev, p10, p90;  // per time step, m
  std::vector<double> final_m;                     // sorted
  double overall_rmse = 0, mean_std = 0;
  int goals = 0;
  double within_1cm() const {
    int n = 0;
    for (double x : final_m) n += x < kSettleBandM;
    return final_m.empty() ? NAN : static_cast<double>(n) / static_cast<double>(final_m.size());
  }
  double quantile(double q) const {  // nearest rank
    if (final_m.empty()) return NAN;
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(final_m.size()))) ;
    return final_m[std::min(final_m.size() - 1, i == 0 ? 0 : i - 1)];
  }
};

RandomStats random_stats(const std::vector<const json*>& runs) {
  RandomStats s;
  s.goals = static_cast<int>(runs.size());
  if (runs.empty()) return s;
  const std::size_t steps = (*runs[0])["curves"]["rows"].size();
  double total_sq = 0, total_n = 0, std_sum = 0;
  std::vector<double> column(runs.size());
  for (std::size_t k = 0; k < steps; ++k) {
    double sq = 0, sum = 0;
    for (std::size_t g = 0; g < runs.size(); ++g) {
      const auto& rows = (*runs[g])["curves"]["rows"];
      column[g] = k < rows.size() ? rows[k][1].get<double>() : rows.back()[1].get<double>();
      sq += column[g] * column[g];
      sum += column[g];
    }
    const double n = static_cast<double>(runs.size());
    const double mean = sum / n;
    s.t.push_back((*runs[0])["curves"]["rows"][k][0].get<double>());
    s.rmse.push_back(std::sqrt(sq / n));
    s.std_dev.push_back(std::sqrt(std::max(0.0, sq / n - mean * mean)));
    std::sort(column.begin(), column.end());
    auto rank = [&](double q) { return column[std::min(column.size() - 1, static_cast<std::size_t>(q * (n - 1) + 0.5))]; };
    s.p10.push_back(rank(0.1));
    s.p90.push_back(rank(0.9));
    total_sq += sq;
    total_n += n;
    std_sum += s.std_dev.back();
  }
  s.overall_rmse = std::sqrt(total_sq / total_n);
  s.mean_std = std_sum / static_cast<double>(steps);
  for (const json* r : runs) s.final_m.push_back((*r)["metrics"]["goals"][0]["ee_error_final_m"].get<double>());
  std::sort(s.final_m.begin(), s.final_m.end());
  return s;
}

// ---------------------------------------------------------------- looking results up

struct Results {
  const ReportPlan& plan;
  const std::vector<json>& results;
  const Experiment* experiment(const std::string& name) const {
    for (const auto& e : plan.experiments)
      if (e.name == name) return &e;
    return nullptr;
  }
  const Variant* variant(const std::string& exp, std::size_t group, const std::string& id) const {
    const Experiment* e = experiment(exp);
    if (!e || group >= e->variants.size()) return nullptr;
    for (const auto& v : e->variants[group])
      if (v.id == id) return &v;
    return nullptr;
  }
  std::optional<SequenceStats> sequence(const std::string& exp, const std::string& id, std::size_t group = 0) const {
    const Variant* v = variant(exp, group, id);
    if (!v) return std::nullopt;
    return sequence_stats(results[v->jobs.front()]);
  }
  // Over the variant's first `max_goals` goals (all by default).
  std::optional<RandomStats> random(const std::string& group, const std::string& id,
                                    std::size_t max_goals = SIZE_MAX) const {
    const Experiment* e = experiment("random");
    if (!e) return std::nullopt;
    for (std::size_t g = 0; g < e->groups.size(); ++g)
      if (e->groups[g] == group) {
        const Variant* v = variant("random", g, id);
        if (!v) return std::nullopt;
        return random_stats(first_runs(*v, max_goals));
      }
    return std::nullopt;
  }
  std::vector<const json*> first_runs(const Variant& v, std::size_t max_goals = SIZE_MAX) const {
    std::vector<const json*> runs;
    for (std::size_t j : v.jobs) {
      if (runs.size() == max_goals) break;
      runs.push_back(&results[j]);
    }
    return runs;
  }
};

// Differences smaller than this share of the larger value are not counted as a difference.
constexpr double kMargin = 0.01;
bool clearly_less(double a, double b) { return a < b * (1.0 - kMargin); }
// "Covering the camera changes the result": at mm-level final errors 20 % is a difference the camera
// makes, not the 1 % of plain rounding between two runs.
constexpr double kCameraMatters = 1.2;

Claim missing(Claim c, const std::string& what) {
  c.verdict = Verdict::not_comparable;
  c.numbers = "-";
  c.why = what + " not run (--only)";
  return c;
}

}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::held: return "held";
    case Verdict::not_held: return "not held";
    case Verdict::not_comparable: return "not comparable";
  }
  return "?";
}

std::vector<Claim> judge_claims(const ReportPlan& plan, const std::vector<json>& results) {
  const Results R{plan, results};
  std::vector<Claim> claims;
  auto verdict = [](bool ok) { return ok ? Verdict::held : Verdict::not_held; };

  {  // 1
    Claim c{"sequence-reach", "MAIF reaches the five sequential goals", "", Verdict::not_comparable, ""};
    const auto m = R.sequence("sequence", "maif");
    if (!m) claims.push_back(missing(c, "sequence"));
    else {
      c.numbers = std::to_string(m->reached) + "/5 within 1 cm; final EE error " + list(m->final_mm, "%.1f") + " mm";
      c.verdict = verdict(m->reached == 5);
      c.why = "held if every goal's final EE error < 1 cm";
      claims.push_back(c);
    }
  }
  const auto maif = R.sequence("vision", "maif"), paif = R.sequence("vision", "paif"),
             occluded = R.sequence("vision", "maif_occluded"), noisy = R.sequence("vision", "maif_visual_noise");
  {  // 2-4
    Claim best{"vision-best", "MAIF has the best sequential-reaching response, PAIF the worst (EE RMSE)", "", Verdict::not_comparable, ""};
    Claim occ{"vision-occluded", "With the camera occluded MAIF approaches PAIF", "", Verdict::not_comparable, ""};
    Claim noise{"vision-noise", "With visual noise N(0, 0.25) MAIF lies between MAIF and occluded MAIF", "", Verdict::not_comparable, ""};
    if (!maif || !paif || !occluded || !noisy) {
      claims.push_back(missing(best, "vision"));
      claims.push_back(missing(occ, "vision"));
      claims.push_back(missing(noise, "vision"));
    } else {
      const std::string nums = "EE RMSE: MAIF " + fmt("%.4f", maif->rmse_m) + ", noisy " + fmt("%.4f", noisy->rmse_m) +
                               ", occluded " + fmt("%.4f", occluded->rmse_m) + ", PAIF " + fmt("%.4f", paif->rmse_m) +
                               " m; mean final EE error " + fmt("%.1f", maif->final_mean()) + " / " +
                               fmt("%.1f", noisy->final_mean()) + " / " + fmt("%.1f", occluded->final_mean()) + " / " +
                               fmt("%.1f", paif->final_mean()) + " mm";
      best.numbers = occ.numbers = noise.numbers = nums;
      best.verdict = verdict(clearly_less(maif->rmse_m, std::min({paif->rmse_m, occluded->rmse_m, noisy->rmse_m})) &&
                             paif->rmse_m >= std::max({maif->rmse_m, occluded->rmse_m, noisy->rmse_m}));
      best.why = "held if MAIF's RMSE is at least 1 % below each other variant's and PAIF's is the highest";
      occ.verdict = verdict(clearly_less(maif->rmse_m, occluded->rmse_m) &&
                            std::abs(occluded->rmse_m - paif->rmse_m) < std::abs(maif->rmse_m - paif->rmse_m));
      occ.why = "held if occluding raises MAIF's RMSE by at least 1 % and moves it towards PAIF's";
      noise.verdict = verdict(clearly_less(maif->rmse_m, noisy->rmse_m) && clearly_less(noisy->rmse_m, occluded->rmse_m));
      noise.why = "held if RMSE(MAIF) < RMSE(noisy) < RMSE(occluded), each step at least 1 %";
      claims.push_back(best);
      claims.push_back(occ);
      claims.push_back(noise);
    }
  }
  {  // The vision issue's "covering the camera changes the result", on the final errors: the sequence's
     // RMSE is dominated by the moves between goals, which the camera hardly changes.
    Claim c{"vision-final", "(vision issue) Covering the camera makes MAIF end the sequence's goals farther off", "",
            Verdict::not_comparable, ""};
    if (!maif || !occluded) claims.push_back(missing(c, "vision"));
    else {
      c.numbers = "mean final EE error with the camera " + fmt("%.1f", maif->final_mean()) + " mm (" +
                  list(maif->final_mm, "%.1f") + "), occluded " + fmt("%.1f", occluded->final_mean()) + " mm (" +
                  list(occluded->final_mm, "%.1f") + ")";
      c.verdict = verdict(occluded->final_mean() >= kCameraMatters * maif->final_mean());
      c.why = "held if occluded MAIF's mean final EE error is at least 1.2x MAIF's with the camera";
      claims.push_back(c);
    }
  }
  {  // 5
    Claim c{"imagine-faster", "Mental simulation converges faster than the real arm", "", Verdict::not_comparable, ""};
    const auto imagined = R.sequence("imagine", "maif_imagined"), real = R.sequence("sequence", "maif");
    if (!imagined || !real) claims.push_back(missing(c, "imagine or sequence"));
    else {
      c.numbers = "mean settle time imagined " + fmt("%.2f", imagined->settle_mean()) + " s (" + list(imagined->settle_s) +
                  "), real " + fmt("%.2f", real->settle_mean()) + " s (" + list(real->settle_s) + ")";
      c.verdict = verdict(clearly_less(imagined->settle_mean(), real->settle_mean()));
      if (imagined->settled() + real->settled() == 0) c.verdict = Verdict::not_comparable;
      c.why = "held if the imagined mean settle time (1 cm band; a goal not settled counts as its whole duration) is at "
              "least 1 % below the real one; not comparable if no goal settled in either";
      claims.push_back(c);
    }
  }
  // 6-10: random goals
  auto random_claim = [&](Claim c, const std::string& group, auto&& judge) {
    const auto m = R.random(group, "maif"), p = R.random(group, "paif"), b = R.random(group, "bpc"),
               braw = R.random(group, "bpc_raw");
    if (!m || !p || !b || !braw) return missing(c, "random");
    c.numbers = "EE RMSE (mean across-goal std) over " + std::to_string(m->goals) + " goals: MAIF " +
                fmt("%.3f", m->overall_rmse) + " (" + fmt("%.3f", m->mean_std) + "), PAIF " + fmt("%.3f", p->overall_rmse) +
                " (" + fmt("%.3f", p->mean_std) + "), BPC " + fmt("%.3f", b->overall_rmse) + " (" + fmt("%.3f", b->mean_std) +
                "), BPC raw " + fmt("%.3f", braw->overall_rmse) + " (" + fmt("%.3f", braw->mean_std) + ") m; median final " +
                fmt("%.1f", 1000 * m->quantile(0.5)) + " / " + fmt("%.1f", 1000 * p->quantile(0.5)) + " / " +
                fmt("%.1f", 1000 * b->quantile(0.5)) + " / " + fmt("%.1f", 1000 * braw->quantile(0.5)) + " mm";
    judge(c, *m, *p, *b, *braw);
    return c;
  };
  claims.push_back(random_claim(
      {"random-ideal-bpc", "Random goals, ideal: BPC has the lowest RMSE", "", Verdict::not_comparable, ""}, "ideal",
      [&](Claim& c, const RandomStats& m, const RandomStats& p, const RandomStats& b, const RandomStats&) {
        c.verdict = verdict(b.overall_rmse < std::min(m.overall_rmse, p.overall_rmse));
        c.why = "held if BPC's (with its goal filter) RMSE over all goals and time steps is below MAIF's and PAIF's";
      }));
  claims.push_back(random_claim(
      {"random-ideal-maif", "Random goals, ideal: MAIF is more accurate than PAIF", "", Verdict::not_comparable, ""},
      "ideal", [&](Claim& c, const RandomStats& m, const RandomStats& p, const RandomStats&, const RandomStats&) {
        c.verdict = verdict(clearly_less(m.quantile(0.5), p.quantile(0.5)));
        c.why = "held if MAIF's median final EE error is at least 1 % below PAIF's";
      }));
  for (const std::string group : {"noise0.5", "noise0.01"}) {
    const std::string level = group == "noise0.5" ? "0.5 (the paper's)" : "0.01";
    claims.push_back(random_claim(
        {"random-" + group, "Random goals, joint noise variance " + level + ": MAIF has the lowest RMSE and spread", "",
         Verdict::not_comparable, ""},
        group, [&](Claim& c, const RandomStats& m, const RandomStats& p, const RandomStats& b, const RandomStats& braw) {
          c.verdict = verdict(clearly_less(m.overall_rmse, std::min({p.overall_rmse, b.overall_rmse, braw.overall_rmse})) &&
                              clearly_less(m.mean_std, std::min({p.mean_std, b.mean_std, braw.mean_std})));
          c.why = "held if MAIF's RMSE and its mean across-goal standard deviation are each at least 1 % below PAIF's and "
                  "both BPCs'";
        }));
  }
  {
    Claim c{"random-camera", "(vision issue) Under joint noise 0.5 the camera lowers MAIF's EE RMSE", "", Verdict::not_comparable, ""};
    // On the goals occluded MAIF ran (the first 100 of a full run).
    const auto o = R.random("noise0.5", "maif_occluded");
    const auto m = o ? R.random("noise0.5", "maif", static_cast<std::size_t>(o->goals)) : std::nullopt;
    if (!m || !o) claims.push_back(missing(c, "random"));
    else {
      c.numbers = "EE RMSE over the first " + std::to_string(o->goals) + " goals: MAIF " + fmt("%.4f", m->overall_rmse) +
                  " m, occluded " + fmt("%.4f", o->overall_rmse) + " m";
      c.verdict = verdict(clearly_less(m->overall_rmse, o->overall_rmse));
      c.why = "held if MAIF's RMSE is at least 1 % below occluded MAIF's";
      claims.push_back(c);
    }
  }
  {  // Jupiter
    const auto m = R.sequence("jupiter", "maif"), o = R.sequence("jupiter", "maif_occluded"), p = R.sequence("jupiter", "paif"),
               b = R.sequence("jupiter", "bpc");
    Claim steady{"jupiter-bpc", "Jupiter gravity: BPC keeps steady-state errors, MAIF does not", "", Verdict::not_comparable, ""};
    Claim least{"jupiter-least", "Jupiter gravity: MAIF is the least affected (EE RMSE)", "", Verdict::not_comparable, ""};
    Claim faster{"jupiter-faster", "Jupiter gravity: MAIF responds faster than PAIF", "", Verdict::not_comparable, ""};
    Claim images{"jupiter-images", "... because images are not affected by gravity (camera vs occluded MAIF)", "", Verdict::not_comparable, ""};
    if (!m || !o || !p || !b) {
      for (Claim* c : {&steady, &least, &faster, &images}) claims.push_back(missing(*c, "jupiter"));
    } else {
      steady.numbers = "final EE error BPC " + list(b->final_mm, "%.1f") + " mm, MAIF " + list(m->final_mm, "%.1f") + " mm";
      steady.verdict = verdict(b->final_mean() >= 10.0 && m->reached == static_cast<int>(m->final_mm.size()));
      steady.why = "held if BPC's mean final EE error is at least 1 cm and MAIF ends every goal within 1 cm";
      least.numbers = "EE RMSE MAIF " + fmt("%.4f", m->rmse_m) + ", PAIF " + fmt("%.4f", p->rmse_m) + ", BPC " + fmt("%.4f", b->rmse_m) + " m";
      least.verdict = verdict(clearly_less(m->rmse_m, std::min(p->rmse_m, b->rmse_m)));
      least.why = "held if MAIF's RMSE is at least 1 % below PAIF's and BPC's";
      faster.numbers = "mean settle time MAIF " + fmt("%.2f", m->settle_mean()) + " s (" + list(m->settle_s) + "), PAIF " +
                       fmt("%.2f", p->settle_mean()) + " s (" + list(p->settle_s) + ")";
      faster.verdict = verdict(clearly_less(m->settle_mean(), p->settle_mean()));
      faster.why = "held if MAIF's mean settle time (unsettled goals count as their duration) is at least 1 % below PAIF's; "
                   "not comparable if no goal settled in either";
      if (m->settled() + p->settled() == 0) faster.verdict = Verdict::not_comparable;
      images.numbers = "mean settle time camera " + fmt("%.2f", m->settle_mean()) + " s, occluded " + fmt("%.2f", o->settle_mean()) +
                       " s; EE RMSE " + fmt("%.4f", m->rmse_m) + " / " + fmt("%.4f", o->rmse_m) + " m";
      images.verdict = verdict(m->settle_mean() < 0.95 * o->settle_mean());
      images.why = "held if the camera shortens MAIF's mean settle time by at least 5 % against occluded MAIF; not "
                   "comparable if no goal settled in either";
      if (m->settled() + o->settled() == 0) images.verdict = Verdict::not_comparable;
      for (Claim* c : {&steady, &least, &faster, &images}) claims.push_back(*c);
    }
  }
  {  // compliance
    const Experiment* e = R.experiment("compliance");
    Claim paper{"compliance-paper", "Stiffness 0.61 -> 0.01 N m/rad: MAIF overshoots less and responds faster than PAIF", "",
                Verdict::not_comparable, ""};
    Claim variant{"compliance-variant", "The same claim with a spring that matters here (20 % of tau_max per rad)", "",
                  Verdict::not_comparable, ""};
    if (!e) {
      claims.push_back(missing(paper, "compliance"));
      claims.push_back(missing(variant, "compliance"));
    } else {
      auto judge = [&](Claim& c, std::size_t group) {
        const auto m = R.sequence("compliance", "maif", group), p = R.sequence("compliance", "paif", group),
                   b = R.sequence("compliance", "bpc", group);
        c.numbers = "mean overshoot MAIF " + fmt("%.1f", m->overshoot_mean()) + ", PAIF " + fmt("%.1f", p->overshoot_mean()) +
                    ", BPC " + fmt("%.1f", b->overshoot_mean()) + " mm; mean settle " + fmt("%.2f", m->settle_mean()) + " / " +
                    fmt("%.2f", p->settle_mean()) + " / " + fmt("%.2f", b->settle_mean()) + " s; final " +
                    fmt("%.1f", m->final_mean()) + " / " + fmt("%.1f", p->final_mean()) + " / " + fmt("%.1f", b->final_mean()) + " mm";
        c.verdict = verdict(clearly_less(m->overshoot_mean(), p->overshoot_mean()) && clearly_less(m->settle_mean(), p->settle_mean()));
        c.why = "held if MAIF's mean overshoot and mean settle time are each at least 1 % below PAIF's; not comparable if "
                "no goal settled in either";
        if (m->settled() + p->settled() == 0) c.verdict = Verdict::not_comparable;
      };
      judge(paper, 1);
      judge(variant, 2);
      // Whether the paper's change does anything on this plant: the largest change of any final EE error
      // between 0.61 and 0.01 N m/rad.
      double largest = 0;
      for (const std::string id : {"maif", "paif", "bpc"}) {
        const auto before = R.sequence("compliance", id, 0), after = R.sequence("compliance", id, 1);
        for (std::size_t g = 0; g < before->final_mm.size(); ++g)
          largest = std::max(largest, std::abs(before->final_mm[g] - after->final_mm[g]));
      }
      paper.numbers += "; largest change of a final EE error from 0.61 to 0.01 N m/rad: " + fmt("%.2f", largest) + " mm";
      if (largest < 0.5) {
        paper.verdict = Verdict::not_comparable;
        paper.why = "not comparable: the change moves no final EE error by 0.5 mm or more, the spring is negligible on this "
                    "plant; the variant below tests the claim";
      }
      claims.push_back(paper);
      claims.push_back(variant);
    }
  }
  {  // noisy sequence
    Claim c{"noisy-sequence", "Sequence under joint noise 0.5: MAIF is the smoothest, PAIF oscillates more, BPC the most", "",
            Verdict::not_comparable, ""};
    const auto m = R.sequence("noisy-sequence", "maif"), p = R.sequence("noisy-sequence", "paif"),
               b = R.sequence("noisy-sequence", "bpc");
    if (!m || !p || !b) claims.push_back(missing(c, "noisy-sequence"));
    else {
      c.numbers = "EE jitter (RMS change per 10 ms) MAIF " + fmt("%.2f", m->jitter_mm) + ", PAIF " + fmt("%.2f", p->jitter_mm) +
                  ", BPC " + fmt("%.2f", b->jitter_mm) + " mm; EE RMSE " + fmt("%.4f", m->rmse_m) + " / " + fmt("%.4f", p->rmse_m) +
                  " / " + fmt("%.4f", b->rmse_m) + " m";
      c.verdict = verdict(clearly_less(m->jitter_mm, p->jitter_mm) && clearly_less(p->jitter_mm, b->jitter_mm));
      c.why = "held if jitter(MAIF) < jitter(PAIF) < jitter(BPC), each step at least 1 %";
      claims.push_back(c);
    }
  }
  {  // encoder bias
    Claim c{"bias-3x", "(vision issue) With 0.1 rad encoder bias on q1, q2 MAIF with the camera ends 3x closer to the goal "
                       "than occluded MAIF and PAIF", "", Verdict::not_comparable, ""};
    const auto m = R.sequence("bias", "maif"), o = R.sequence("bias", "maif_occluded"), p = R.sequence("bias", "paif");
    if (!m || !o || !p) claims.push_back(missing(c, "bias"));
    else {
      c.numbers = "mean final EE error from the true goal: camera " + fmt("%.1f", m->final_mean()) + ", occluded " +
                  fmt("%.1f", o->final_mean()) + ", PAIF " + fmt("%.1f", p->final_mean()) + " mm";
      c.verdict = verdict(3.0 * m->final_mean() <= std::min(o->final_mean(), p->final_mean()));
      c.why = "held if the camera's mean final error is at most a third of occluded MAIF's and of PAIF's";
      claims.push_back(c);
    }
  }
  return claims;
}

namespace {

// ---------------------------------------------------------------- the document: Markdown and HTML at once

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("report: cannot read '" + p.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Document {
 public:
  explicit Document(fs::path dir) : dir_(std::move(dir)) {}
  void heading(int level, const std::string& text) {
    md_ += std::string(static_cast<std::size_t>(level), '#') + " " + text + "\n\n";
    html_ += "<h" + std::to_string(level) + ">" + html_escape(text) + "</h" + std::to_string(level) + ">\n";
  }
  void paragraph(const std::string& text) {
    md_ += text + "\n\n";
    html_ += "<p>" + html_escape(text) + "</p>\n";
  }
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
             const std::string& id = "", const std::vector<std::string>& row_classes = {}) {
    md_ += "|";
    for (const auto& h : header) {
      md_ += ' ';
      md_ += md_cell(h);
      md_ += " |";
    }
    md_ += "\n|";
    for (std::size_t i = 0; i < header.size(); ++i) md_ += "---|";
    md_ += "\n";
    html_ += id.empty() ? "<table>\n<tr>" : "<table id=\"" + id + "\">\n<tr>";
    for (const auto& h : header) html_ += "<th>" + html_escape(h) + "</th>";
    html_ += "</tr>\n";
    for (std::size_t r = 0; r < rows.size(); ++r) {
      md_ += "|";
      for (const auto& c : rows[r]) {
        md_ += ' ';
        md_ += md_cell(c);
        md_ += " |";
      }
      md_ += "\n";
      html_ += r < row_classes.size() ? "<tr class=\"" + row_classes[r] + "\">" : "<tr>";
      for (const auto& c : rows[r]) html_ += "<td>" + html_escape(c) + "</td>";
      html_ += "</tr>\n";
    }
    md_ += "\n";
    html_ += "</table>\n";
  }
  // A PNG under dir: linked from the Markdown, inlined in the HTML.
  void image(const std::string& relative, const std::string& alt) {
    md_ += "![" + alt + "](" + relative + ")\n\n";
    const std::string bytes = read_bytes(dir_ / relative);
    html_ += "<figure><img alt=\"" + html_escape(alt) + "\" src=\"data:image/png;base64," +
             base64_encode(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()) + "\"><figcaption>" +
             html_escape(alt) + "</figcaption></figure>\n";
  }
  std::string markdown() const { return md_; }
  std::string html(const std::string& title) const {
    return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html_escape(title) +
           "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222;background:#fff}"
           "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #999;padding:4px 8px;text-align:left;"
           "vertical-align:top}th{background:#e8e8e8}tr.held td:nth-child(4){background:#cfc}tr.not-held "
           "td:nth-child(4){background:#fcc}tr.not-comparable td:nth-child(4){background:#eee}img{max-width:100%}"
           "figure{margin:1em 0}</style></head>\n<body>\n" + html_ + "</body></html>\n";
  }

 private:
  fs::path dir_;
  std::string md_, html_;
};

// ---------------------------------------------------------------- CSV and figures

class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> header) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (i) text_ += ',';
      text_ += header[i];
    }
    text_ += "\n";
  }
  void row(const std::vector<double>& values) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i) text_ += ',';
      text_ += fmt("%.6g", values[i]);
    }
    text_ += "\n";
  }
  void write(const fs::path& path) const { write_file_atomically(path, text_, FileSync::rename_only); }

 private:
  std::string text_;
};

// The full curves of one job as CSV (columns as recorded, report_jobs.hpp).
void write_job_csv(const json& result, const fs::path& path) {
  std::vector<std::string> header;
  for (const auto& c : result["curves"]["columns"]) header.push_back(c.get<std::string>());
  CsvWriter csv(header);
  for (const auto& row : result["curves"]["rows"]) {
    std::vector<double> v;
    for (const auto& x : row) v.push_back(x.get<double>());
    csv.row(v);
  }
  csv.write(path);
}

// One column of several jobs side by side: t, <id>... (the jobs have the same sample times).
void write_column_csv(const std::vector<std::pair<std::string, const json*>>& runs, const std::string& column,
                      const fs::path& path) {
  std::vector<std::string> header = {"t"};
  std::vector<int> index;
  for (const auto& [id, r] : runs) {
    header.push_back(id);
    const auto& cols = (*r)["curves"]["columns"];
    int found = -1;
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == column) found = static_cast<int>(i);
    if (found < 0) throw std::runtime_error("report: job " + (*r)["key"].get<std::string>() + " has no column " + column);
    index.push_back(found);
  }
  CsvWriter csv(header);
  const auto& first = (*runs[0].second)["curves"]["rows"];
  for (std::size_t k = 0; k < first.size(); ++k) {
    std::vector<double> v = {first[k][0].get<double>()};
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const auto& rows = (*runs[i].second)["curves"]["rows"];
      v.push_back(rows[std::min(k, rows.size() - 1)][static_cast<std::size_t>(index[i])].get<double>());
    }
    csv.row(v);
  }
  csv.write(path);
}

std::string plot(const fs::path& dir, const std::string& name, const std::string& title, const std::string& ylabel,
                 const std::vector<std::string>& series, const std::vector<std::pair<std::string, std::string>>& bands = {},
                 bool log_y = false, const std::string& csv_name = "", const std::vector<int>& band_series = {}) {
  LinePlotRequest r;
  r.csv = dir / "csv" / ((csv_name.empty() ? name : csv_name) + ".csv");
  r.out_dir = dir / "figures";
  r.name = name;
  r.title = title;
  r.xlabel = "t (s)";
  r.ylabel = ylabel;
  r.x = "t";
  r.series = series;
  r.bands = bands;
  r.band_series = band_series;
  r.lines = true;
  r.log_y = log_y;
  write_line_plot(r);
  return "figures/" + name + ".png";
}

std::vector<std::string> joint_columns(const std::string& prefix) {
  std::vector<std::string> out;
  for (int i = 1; i <= 7; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

// The strip of camera frames (top row) and predicted images (bottom row) at the end of every goal.
std::string write_strip(const json& result, const fs::path& dir, const std::string& name) {
  const auto& strip = result["strip"];
  if (strip.empty()) return "";
  const int w = strip[0]["width"].get<int>(), h = strip[0]["height"].get<int>(), gap = 4;
  const int n = static_cast<int>(strip.size());
  const int width = n * w + (n - 1) * gap, height = 2 * h + gap;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width * height), 128);
  for (int i = 0; i < n; ++i) {
    const std::string rows[2] = {base64_decode(strip[static_cast<std::size_t>(i)]["camera"].get<std::string>()),
                                 base64_decode(strip[static_cast<std::size_t>(i)]["predicted"].get<std::string>())};
    for (int r = 0; r < 2; ++r) {
      if (rows[r].size() != static_cast<std::size_t>(w * h)) continue;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          pixels[static_cast<std::size_t>((r * (h + gap) + y) * width + i * (w + gap) + x)] =
              static_cast<std::uint8_t>(rows[r][static_cast<std::size_t>(y * w + x)]);
    }
  }
  AtomicFile file(dir / "figures" / (name + ".png"), FileSync::rename_only);
  plant::write_gray_png(file.temporary().string(), width, height, pixels);
  file.commit();
  return "figures/" + name + ".png";
}

std::vector<std::string> sequence_row(const std::string& label, const SequenceStats& s) {
  return {label, list(s.final_mm, "%.1f"), list(s.settle_s), fmt("%.1f", s.overshoot_mean()), fmt("%.4f", s.rmse_m),
          fmt("%.1f", s.max_tau), fmt("%.2f", s.jitter_mm)};
}
const std::vector<std::string> kSequenceHeader = {"run", "final EE error per goal (mm)", "settle time per goal (s)",
                                                  "mean overshoot (mm)", "EE RMSE (m)", "max |tau| (N m)",
                                                  "EE jitter (mm / 10 ms)"};

}  // namespace

void render_report(const ReportPlan& plan, const fs::path& dir) {
  const std::string model = model_hash();
  std::vector<json> results;
  results.reserve(plan.jobs.size());
  std::size_t absent = 0;
  std::string first_absent;
  for (const auto& spec : plan.jobs) {
    auto r = load_job(dir, spec, job_fingerprint(spec, model));
    if (!r) {
      if (absent++ == 0) first_absent = spec.key;
      results.emplace_back();
    } else {
      results.push_back(std::move(*r));
    }
  }
  if (absent)
    throw std::runtime_error("report: " + std::to_string(absent) + " of " + std::to_string(plan.jobs.size()) +
                             " jobs have no valid result in " + dir.string() + " (first: " + first_absent + ")");
  std::error_code ec;
  fs::create_directories(dir / "csv", ec);
  fs::create_directories(dir / "figures", ec);
  if (ec) throw std::runtime_error("report: cannot create " + (dir / "figures").string());

  Document doc(dir);
  const std::string title = "maif report: the paper's experiments";
  doc.heading(1, title);
  doc.paragraph(std::string(plan.config.quick ? "Quick run (--quick): every goal 0.5 s, 2 random goals; the numbers test "
                                                "the machinery, not the paper's claims. "
                                              : "") +
                "Model weights SHA-256 " + model + "; report version " + std::to_string(kReportVersion) + "; " +
                std::to_string(plan.jobs.size()) + " episodes. Every number below is computed from DIR/jobs/*.json; "
                "every curve is in DIR/csv/.");
  const std::vector<Claim> claims = judge_claims(plan, results);
  doc.heading(2, "Claims");
  {
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> classes;
    for (const auto& c : claims) {
      rows.push_back({c.id, c.claim, c.numbers, to_string(c.verdict), c.why});
      classes.push_back(c.verdict == Verdict::held ? "held" : c.verdict == Verdict::not_held ? "not-held" : "not-comparable");
    }
    doc.table({"id", "claim (the paper)", "numbers (this run)", "verdict", "test and threshold"}, rows, "claims", classes);
  }

  const Results R{plan, results};
  for (const auto& e : plan.experiments) {
    doc.heading(2, e.title + " (" + e.name + ")");
    if (!e.note.empty()) doc.paragraph(e.note);
    if (e.random) {
      for (std::size_t g = 0; g < e.groups.size(); ++g) {
        std::vector<std::string> header = {"t"}, series;
        std::vector<std::pair<std::string, std::string>> bands;
        std::vector<RandomStats> stats;
        for (const auto& v : e.variants[g]) {
          stats.push_back(random_stats(R.first_runs(v)));
          for (const char* s : {"_rmse", "_std", "_p10", "_p90"}) header.push_back(v.id + s);
          series.push_back(v.id + "_rmse");
        }
        CsvWriter csv(header);
        for (std::size_t k = 0; k < stats[0].t.size(); ++k) {
          std::vector<double> row = {stats[0].t[k]};
          for (const auto& s : stats)
            for (double x : {s.rmse[k], s.std_dev[k], s.p10[k], s.p90[k]}) row.push_back(x);
          csv.row(row);
        }
        const std::string name = "random_" + e.groups[g];
        csv.write(dir / "csv" / (name + ".csv"));
        // The spread of MAIF and PAIF as bands (10th to 90th percentile), the others as lines only.
        std::vector<int> band_series;
        for (std::size_t i = 0; i < e.variants[g].size(); ++i) {
          const Variant& v = e.variants[g][i];
          if (v.id != "maif" && v.id != "paif") continue;
          bands.emplace_back(v.id + "_p10", v.id + "_p90");
          band_series.push_back(static_cast<int>(i));
        }
        const std::string level = e.groups[g] == "ideal" ? "ideal sensors" : "joint noise variance " + e.groups[g].substr(5);
        doc.heading(3, level);
        doc.image(plot(dir, name, "Random goals, " + level + ": EE RMSE across goals per time step (bands: p10..p90)",
                       "EE error (m)", series, bands, false, "", band_series),
                  "random goals, " + level);
        std::vector<std::vector<std::string>> rows;
        auto add_row = [&](const std::string& label, const RandomStats& st) {
          rows.push_back({label, std::to_string(st.goals), fmt("%.1f %%", 100.0 * st.within_1cm()),
                          fmt("%.1f", 1000 * st.quantile(0.5)), fmt("%.1f", 1000 * st.quantile(0.9)),
                          fmt("%.4f", st.overall_rmse), fmt("%.4f", st.mean_std)});
        };
        for (std::size_t i = 0; i < stats.size(); ++i) {
          add_row(e.variants[g][i].label, stats[i]);
          // A variant on fewer goals (occluded MAIF) is followed by the first variant (MAIF) on the same goals.
          if (stats[i].goals < stats[0].goals)
            add_row(e.variants[g][0].label + ", the same " + std::to_string(stats[i].goals) + " goals",
                    random_stats(R.first_runs(e.variants[g][0], static_cast<std::size_t>(stats[i].goals))));
        }
        doc.table({"controller", "goals", "final EE error < 1 cm", "median final (mm)", "p90 final (mm)",
                   "EE RMSE (m)", "mean across-goal std (m)"},
                  rows);
      }
      continue;
    }
    for (std::size_t g = 0; g < e.groups.size(); ++g) {
      const std::string name = e.groups.size() > 1 ? e.name + "_" + e.groups[g] : e.name;
      std::vector<std::pair<std::string, const json*>> runs;
      std::vector<std::string> ids;
      std::vector<std::vector<std::string>> rows;
      for (const auto& v : e.variants[g]) {
        runs.emplace_back(v.id, &results[v.jobs.front()]);
        ids.push_back(v.id);
        rows.push_back(sequence_row(v.label, sequence_stats(results[v.jobs.front()])));
      }
      if (e.groups.size() > 1) doc.heading(3, e.groups[g]);
      const std::string file = name + "_ee_error";
      write_column_csv(runs, "ee_err", dir / "csv" / (file + ".csv"));
      doc.image(plot(dir, file, e.title + (e.groups.size() > 1 ? ", " + e.groups[g] : "") + ": EE error", "EE error (m)", ids),
                e.title + ": EE error");
      doc.table(kSequenceHeader, rows);
      if (e.name == "sequence" || e.name == "imagine") {
        for (const auto& v : e.variants[g]) {
          const json& r = results[v.jobs.front()];
          const std::string base = e.name + "_" + v.id;
          write_job_csv(r, dir / "csv" / (base + ".csv"));
          const auto& cols = r["curves"]["columns"];
          auto has = [&](const std::string& c) { return std::find(cols.begin(), cols.end(), c) != cols.end(); };
          doc.image(plot(dir, base, v.label + ": joint goal errors q_d - q", "rad", joint_columns("qerr")),
                    v.label + ": joint goal errors");
          if (e.name == "sequence")
            doc.image(plot(dir, base + "_torques", v.label + ": torques", "N m", joint_columns("tau"), {}, false, base),
                      v.label + ": torques");
          auto copy_plot = [&](const std::string& suffix, const std::string& what, const std::string& ylabel,
                               const std::vector<std::string>& series, bool log_y) {
            doc.image(plot(dir, base + suffix, v.label + ": " + what, ylabel, series, {}, log_y, base), v.label + ": " + what);
          };
          if (e.name == "sequence" && has("bge1")) {
            copy_plot("_belief_goal", "belief-goal errors q_d - mu", "rad", joint_columns("bge"), false);
            copy_plot("_perception", "joint perception errors mu - q", "rad", joint_columns("pe"), false);
          }
          if (has("img_err"))
            copy_plot("_image_error", e.name == "imagine" ? "goal-image error" : "image reconstruction error",
                      "mean squared error", {"img_err"}, false);
          const std::string strip = write_strip(r, dir, base + "_strip");
          if (!strip.empty())
            doc.image(strip, v.label + ": camera (top) and predicted image (bottom) at the end of each goal");
        }
      }
    }
  }
  doc.heading(2, "How to read this");
  doc.paragraph("Final EE error: |FK(q) - FK(q_d)| at a goal's last sample, from the true joints (with an encoder bias, "
                "from the true goal). Settle time: from the goal's start to the first sample after which the EE error stays "
                "within 1 cm; '-' if it never does. RMSE per time step: sqrt of the mean over goals of the squared EE "
                "error at that time. EE jitter: the RMS change of the EE error between 10 ms samples. BPC raw feeds goal "
                "steps to the impedance law; BPC uses our first-order goal filter (0.3 s), a motion generator's stand-in. "
                "Differences below 1 % are not counted as differences.");
  write_file_atomically(dir / "report.md", doc.markdown(), FileSync::rename_only);
  write_file_atomically(dir / "report.html", doc.html(title), FileSync::rename_only);
}

}  // namespace maif::app
