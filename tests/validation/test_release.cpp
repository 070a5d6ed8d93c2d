// Slow (multi-step) release of a granular column, coarse (CI): He & Liang, "Slowly Released Columns". The checks are
// exact or geometric: every part adds exactly its lattice mass (round(a_k d_i/dx) rows x d_i/dx columns of rho dx^2),
// the stages follow one another, and a part placed on the deposit never overlaps it (spacing >= the lattice spacing dx,
// up to rounding).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "validation_run.hpp"

using talus::validation::run_example;

namespace {
struct StageRow {
  int stage = 0;
  double aspect_ratio = 0, start_time = 0, rest_time = 0, runout_normalised = 0;
  long particles = 0;
};
std::vector<StageRow> read_stages(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<StageRow> rows;
  if (!std::getline(in, line)) return rows;
  EXPECT_EQ(line, "stage,aspect_ratio,start_time,rest_time,runout,runout_normalised,final_height,particles");
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> c;
    for (std::string f; std::getline(ss, f, ',');) c.push_back(f);
    if (c.size() != 8) {
      ADD_FAILURE() << "bad row in " << file << ": " << line;
      continue;
    }
    rows.push_back({std::stoi(c[0]), std::stod(c[1]), std::stod(c[2]), std::stod(c[3]), std::stod(c[5]),
                    std::stol(c[7])});
  }
  return rows;
}
}  // namespace

// a = 1 + 0.5 at 12 particles across d_i (144 + 72 particles), mu(I) defaults, unidirectional.
TEST(SlowRelease, TwoStepsConserveTheSpecifiedMassAndDoNotOverlap) {
  const auto r = run_example("examples/collapse/column_collapse.yaml",
                             {"scene.resolution=12", "scene.release_schedule=[1.0, 0.5]", "scene.end_time=6"},
                             "release_two_steps");
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "finished") << r.summary["reason"] << " (expected: the last part at rest)";
  const auto stages = read_stages(r.dir / "release_stages.csv");
  ASSERT_EQ(stages.size(), 2u);
  EXPECT_EQ(r.result("stages"), 2.0);
  EXPECT_EQ(stages[0].start_time, 0.0);
  EXPECT_GT(stages[1].start_time, stages[0].start_time);
  EXPECT_GE(stages[1].start_time, stages[0].rest_time) << "the second part went on before the first was at rest";
  EXPECT_GT(stages[1].rest_time, stages[1].start_time);
  // exact lattice counts: d_i/dx = 12 columns, round(a_k * 12) rows
  EXPECT_EQ(stages[0].particles, 12 * 12);
  EXPECT_EQ(stages[1].particles, 12 * 6);
  const double d_i = 0.083, rho = 1600, dx = r.summary["discretisation"]["dx"].get<double>();
  EXPECT_NEAR(dx, d_i / 12, 1e-15);
  const double expected_mass = rho * dx * dx * static_cast<double>(stages[0].particles + stages[1].particles);
  const double mass = r.summary["mass"]["final"].get<double>();
  EXPECT_NEAR(mass, expected_mass, 1e-12 * expected_mass) << "material mass is not that of the two parts";
  EXPECT_EQ(r.summary["particles"]["material"].get<double>(), static_cast<double>(12 * 12 + 12 * 6));
  // placement: nothing closer than the lattice spacing
  EXPECT_GE(r.result("min_spacing_at_placement"), 0.999);
  EXPECT_EQ(r.result("aspect_ratio"), 1.5);
  EXPECT_TRUE(std::filesystem::exists(r.dir / "deposit_profile_stage_1.csv"));
  EXPECT_TRUE(std::filesystem::exists(r.dir / "deposit_profile_stage_2.csv"));
  // the deposit at rest is one body from the back wall to the front: every bin of the final profile up to the
  // front holds material (geometry::surface_heights; the former two-per-bin rule read single-particle bins as holes)
  {
    std::ifstream in(r.dir / "deposit_profile.csv");
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line, "x,height");
    const double front = d_i + r.result("runout");
    long bins = 0, empty = 0;
    while (std::getline(in, line)) {
      double x = 0, h = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &x, &h), 2) << line;
      if (x + 0.5 * dx > front) break;
      ++bins;
      if (!(h > 0.0)) ++empty, ADD_FAILURE() << "empty profile bin at x = " << x << " m, front at " << front << " m";
    }
    EXPECT_GE(bins, std::lround(front / dx) - 1);
    EXPECT_EQ(empty, 0);
  }
  // more material on the same deposit: the front does not move back
  EXPECT_GE(stages[1].runout_normalised, stages[0].runout_normalised - 1.0 / 12);
  std::printf("[ info ] stage runouts/d_i %.3f, %.3f; slope %.1f deg; wedge relation %.3f; min spacing %.3f dx\n",
              stages[0].runout_normalised, stages[1].runout_normalised, r.result("slope_angle"),
              r.result("slow_release_runout_normalised"), r.result("min_spacing_at_placement"));
  talus::validation::remove_run(r);
}

// Four parts of a = 0.25 at 6 particles across: each part alone would round 1.5 rows to 2 (8 rows in all for a total
// a = 1, i.e. 6 rows); cumulative rounding releases exactly the specified total, 6 x 6 particles, in parts of 2/1/2/1.
TEST(SlowRelease, PartsReleaseTheSpecifiedTotalToTheNearestRow) {
  const auto r = run_example("examples/collapse/column_collapse.yaml",
                             {"scene.resolution=6", "scene.release_schedule=[0.25, 0.25, 0.25, 0.25]",
                              "scene.end_time=8", "output.vtk=false"},
                             "release_rounding");
  ASSERT_EQ(r.exit_code, 0) << "see " << r.dir;
  ASSERT_EQ(r.summary["status"], "finished") << r.summary["reason"];
  const auto stages = read_stages(r.dir / "release_stages.csv");
  ASSERT_EQ(stages.size(), 4u);
  long total = 0;
  for (const auto& st : stages) {
    EXPECT_GE(st.particles, 6 * 1);
    EXPECT_LE(st.particles, 6 * 2);
    total += st.particles;
  }
  EXPECT_EQ(total, 6 * 6);
  EXPECT_EQ(r.summary["particles"]["material"].get<double>(), 36.0);
  talus::validation::remove_run(r);
}
