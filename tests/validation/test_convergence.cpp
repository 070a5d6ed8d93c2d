// Refinement of the flagship collapse (examples/collapse/column_collapse.yaml: a = 1.999, mu(I), the lattice start,
// the default time step) at 16, 32 and 64 particles across d_i, one thread each (docs/convergence.md has the study
// with ensembles, two time steps and Mohr-Coulomb: `scripts/talus-tools converge`).
//
// What is asserted. A comparison with an experiment means something only when the numerical uncertainty is well
// below the experimental one (ASME V&V 20-2009; Roache 1998, "Verification and Validation in Computational Science
// and Engineering"): the runout is validated against Lube et al. (2005), whose fits hold between materials and
// set-ups within about +-15% (talus_tools/reference.py, LUBE_BAND). So refining from 32 to 64 across, the resolution
// at which Table 1 is judged, must move the runout by less than that band; otherwise the comparison at 64 across
// would be a statement about the resolution, not about the rheology.
//
// The same holds for the second front of docs/convergence.md, where the deposit is 0.1 d_i thick.
//
// What is not asserted, and why. A convergent discretisation in its asymptotic range has shrinking differences,
// |f_64 - f_32| < |f_32 - f_16|. The ensembles of docs/convergence.md (three realisations per resolution, 2026-12-23)
// do not show it for the runout: mu(I) changes by +0.129 +- 0.050 from 16 to 32, +0.130 +- 0.031 from 32 to 64 and
// +0.094 +- 0.039 from 64 to 128, Mohr-Coulomb 31 deg by +0.335 +- 0.115, +0.410 +- 0.112 and +0.221 +- 0.056; the
// final height's changes grow from 16 to 64 too. The lattice start alone shows 0.231 then 0.104, but its 16-across
// run lies 1.1 standard deviations of the run-to-run scatter below its ensemble's mean, so that ratio is one
// realisation's, not the scheme's. The 0.1 d_i front does not move beyond the scatter from 16 to 128 across (every
// change within two standard errors), so its differences have no trend to assert either. The test prints the
// differences and their ratio.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "validation_run.hpp"

using talus::validation::run_example;

namespace {

// Lube et al. (2005): their fits hold within about +-15% between materials and set-ups (reference.py, LUBE_BAND).
constexpr double kExperimentalBand = 0.15;
// The second front of docs/convergence.md: where the final deposit is 0.1 d_i thick (above 16-across's spacing).
constexpr double kThickness = 0.1;

/// (x - d_i) / d_i at the last x where the final profile (deposit_profile.csv) falls from at least kThickness d_i
/// below it, linearly between bins (NaN without a crossing); as talus_tools/convergence.py's thickness_front.
double thickness_front(const talus::validation::Run& r, double d_i) {
  const auto p = talus::validation::read_csv_columns(r.dir / "deposit_profile.csv");
  const auto& x = p.at("x");
  const auto& h = p.at("height");
  const double ht = kThickness * d_i;
  double out = std::nan("");
  for (std::size_t k = 0; k + 1 < x.size(); ++k)
    if (x[k] >= 0 && h[k] >= ht && h[k + 1] < ht)
      out = (x[k] + (x[k + 1] - x[k]) * (h[k] - ht) / (h[k] - h[k + 1])) / d_i - 1;
  return out;
}

TEST(Convergence, RefiningTheFlagshipFrom32To64AcrossMovesItsRunoutLessThanTheExperimentalBand) {
  std::map<int, double> runout, front, height, rest;
  for (const int n : {16, 32, 64}) {
    const auto r = run_example("examples/collapse/column_collapse.yaml",
                               {"scene.resolution=" + std::to_string(n), "output.vtk=false"},
                               "convergence_" + std::to_string(n));
    ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
    ASSERT_EQ(r.summary["status"], "finished") << r.summary["reason"];
    ASSERT_TRUE(r.summary["results_final"].get<bool>());
    EXPECT_EQ(r.summary["mass"]["final"].get<double>(), r.summary["mass"]["initial"].get<double>());
    runout[n] = r.result("runout_normalised");
    front[n] = thickness_front(r, r.summary["modules"]["scene"]["parameters"]["column"]["width"].get<double>());
    height[n] = r.result("final_height_normalised");
    rest[n] = r.result("time_to_rest");
    ASSERT_TRUE(std::isfinite(runout[n]) && runout[n] > 0) << n << " across";
    ASSERT_TRUE(std::isfinite(front[n]) && front[n] > 0) << n << " across: no 0.1 d_i front in the profile";
    std::printf("[ info ] %2d across: runout %.4f d_i, front at 0.1 d_i %.4f d_i, final height %.4f d_i, time to rest "
                "%.4f s, %.1f s wall\n", n, runout[n], front[n], height[n], rest[n],
                r.summary["wall_time"]["total"].get<double>());
    talus::validation::remove_run(r);
  }
  for (const auto& [name, f] : {std::pair{"runout", runout}, std::pair{"front at 0.1 d_i", front},
                                std::pair{"final height", height}, std::pair{"time to rest", rest}}) {
    const double d1 = f.at(32) - f.at(16), d2 = f.at(64) - f.at(32);
    std::printf("[ info ] %s: 16 -> 32 %+.4f, 32 -> 64 %+.4f, ratio %.2f%s\n", name, d1, d2, std::abs(d2 / d1),
                d1 * d2 > 0 && std::abs(d2) < std::abs(d1) ? "" : " (the differences do not shrink)");
  }
  for (const auto& [name, f] : {std::pair{"runout", runout}, std::pair{"front at 0.1 d_i", front}}) {
    const double change = std::abs(f.at(64) - f.at(32)) / f.at(64);
    EXPECT_LT(change, kExperimentalBand) << "refining from 32 to 64 across moves the " << name << " by "
                                         << 100 * change << "%, more than the +-15% within which Lube et al.'s "
                                         << "fits hold";
  }
}

}  // namespace
