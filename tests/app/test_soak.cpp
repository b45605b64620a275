// The soak monitor on a short run (`maif sim --soak-window S`; the hour-long soak is in README):
// MAIF with the camera on random goals, cut into windows across episodes; nothing non-finite, the
// latent belief bounded, the controller called every period, resident memory not growing by more
// than a leak of one image per step would show in a single window. Timing is printed, not judged.
#include <doctest/doctest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "run_maif.hpp"

using maif::test::run_maif;
using maif::test::slurp;

TEST_CASE("a short soak: 4 windows of 2 s over two random goals, no NaN, z bounded, memory flat") {
  const nlohmann::json s =
      maif::test::run_sim("maif_soak", "--controller maif --task random --goals 2 --seed 5 --soak-window 2 --plots off");
  const nlohmann::json& soak = s["soak"];
  MESSAGE("soak: " << soak.dump());
  REQUIRE(soak["windows"] == 4);
  CHECK(soak["non_finite_steps"] == 0);
  CHECK(s["nan_steps"] == 0);
  CHECK(soak["latent_max_abs"].get<double>() > 0.0);
  CHECK(soak["latent_max_abs"].get<double>() < 100.0);  // measured 7.4
  CHECK(soak["tau_max_abs_nm"].get<double>() <= 87.0);  // the Panda's largest tau_max
  std::istringstream csv(slurp(maif::test::scratch_dir("maif_soak") / "soak.csv"));
  std::string line;
  std::getline(csv, line);
  CHECK(line.rfind("end_s,steps,controller_calls,", 0) == 0);
  std::vector<long> rss;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    REQUIRE(cells.size() == 13);
    CHECK(cells[1] == "2000");  // steps per window
    CHECK(cells[2] == "2000");  // the controller ran every period
    rss.push_back(std::stol(cells[12]));
  }
  REQUIRE(rss.size() == 4);
  // A 64 KB image leaked per step would add 128 MB per window; allow the allocator's settling.
  CHECK(rss.back() - rss[1] < 8 * 1024);
}

TEST_CASE("--soak-window must be a positive number of seconds") {
  for (const std::string v : {"0", "-1", "nan"}) {
    const auto r = run_maif("sim --task hold --duration 0.01 --plots off --soak-window " + v + " --out " +
                            maif::test::scratch_dir("maif_soak_bad").string());
    CAPTURE(v);
    CAPTURE(r.err);
    CHECK(r.exit_code != 0);
    CHECK(r.err.rfind("maif: error: --soak-window", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}
