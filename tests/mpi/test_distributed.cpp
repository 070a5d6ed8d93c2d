// One simulation over several MPI processes (mpiexec -n N talus run) against the same scene on one process: the same
// physics (hydrostatic pressure to the solver's tolerance, the dam-break front within 0.5%), mass to round-off, every
// particle exactly once in every frame across migrations, and the files of a serial run (one summary, one
// diagnostics.csv, a .pvd series of .pvtu frames whose pieces hold every particle once).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "shell.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using talus::testing::read;
using talus::testing::sh;

namespace {

const std::string kSolver = " --set pressure_solver.type=belos --set pressure_solver.tolerance=1e-10";
// Open MPI refuses root (as in a CI container) unless told; one thread per process
const std::string kMpiexec = std::string("env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 ") +
                             TALUS_MPIEXEC;

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("talus_mpi_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// talus run SCENE ARGS on `processes` processes (1: without mpiexec) into `out`; the summary.
json run(int processes, const std::string& scene, const std::string& args, const fs::path& out) {
  // the test's own settings after kSolver: a later --set of the same key wins
  const std::string talus = "env OMP_NUM_THREADS=1 " + std::string(TALUS_EXECUTABLE) + " run " + TALUS_SOURCE_DIR +
                            "/" + scene + kSolver + " " + args + " --quiet -o " + out.string();
  const std::string cmd = processes == 1 ? talus
                                         : kMpiexec + " -n " + std::to_string(processes) +
                                               " --oversubscribe " + talus;
  const auto r = sh(cmd);
  EXPECT_EQ(r.status, 0) << cmd << "\n" << r.out;
  return json::parse(read(out / "summary.json"));
}

/// The particle CSV frame (output.csv_frames): id -> (x, y, p).
std::map<long, std::array<double, 3>> frame(const fs::path& file, std::size_t* rows = nullptr) {
  std::map<long, std::array<double, 3>> m;
  std::istringstream in(read(file));
  std::string line;
  std::getline(in, line);  // header id,kind,x,y,vx,vy,p,...
  std::size_t n = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    m[std::stol(f[0])] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[6])};
    ++n;
  }
  if (rows) *rows = n;
  return m;
}

double last_column(const fs::path& csv, const std::string& column) {
  std::istringstream in(read(csv));
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  std::vector<std::string> h, v;
  std::stringstream hs(header), vs(last);
  for (std::string c; std::getline(hs, c, ',');) h.push_back(c);
  for (std::string c; std::getline(vs, c, ',');) v.push_back(c);
  const auto it = std::find(h.begin(), h.end(), column);
  EXPECT_NE(it, h.end()) << column;
  return it == h.end() ? NAN : std::stod(v[static_cast<std::size_t>(it - h.begin())]);
}

}  // namespace

// A tank at rest: the pressure of every particle on 2 and 4 processes is the one-process pressure to the solver's
// tolerance (relative residual 1e-10: differences ~1e-10 of rho g H), the same particles, the same mass.
TEST(Distributed, HydrostaticPressureIsTheOneProcessPressure) {
  const fs::path d = temp_dir("hydrostatic");
  const std::string args = "--set scene.end_time=0.05 --set output.csv_frames=true --set output.interval=0.05";
  const json one = run(1, "examples/verification/hydrostatic.yaml", args, d / "one");
  const auto p1 = frame(d / "one" / "frames" / "particles_00001.csv");
  const double rho_g_h = 1000 * 9.81 * 0.4;
  for (int n : {2, 4}) {
    const fs::path out = d / fs::path("n").concat(std::to_string(n));
    const json many = run(n, "examples/verification/hydrostatic.yaml", args, out);
    EXPECT_EQ(many["distribution"]["processes"], n);
    EXPECT_EQ(many["particles"], one["particles"]);
    EXPECT_NEAR(many["mass"]["final"].get<double>(), one["mass"]["final"].get<double>(),
                1e-12 * one["mass"]["final"].get<double>());
    const auto pn = frame(out / "frames" / "particles_00001.csv");
    ASSERT_EQ(pn.size(), p1.size());
    double worst = 0;
    for (const auto& [id, v] : p1) worst = std::max(worst, std::abs(pn.at(id)[2] - v[2]));
    EXPECT_LT(worst, 1e-8 * rho_g_h) << n << " processes";
    EXPECT_NEAR(many["results"]["base_pressure"].get<double>(), one["results"]["base_pressure"].get<double>(),
                1e-8 * rho_g_h);
  }
  fs::remove_all(d);
}

// The dam break (Martin & Moyce's column, 40 across) to T = t sqrt(2 g / a) = 3 on 2 and 4 processes: the front within
// 0.5% of the one-process run's (the bound; measured -0.27% and +0.44%: the free surface's flags and the
// shifting amplify round-off, the solver tolerance 1e-8 or 1e-10 changes nothing), the mass to round-off; particles
// cross between the processes' regions (migrated_particles > 0) and every frame holds each particle exactly once, in
// the pieces and gathered (2 processes).
TEST(Distributed, DamBreakFrontAndEveryParticleOnce) {
  const fs::path d = temp_dir("dam_break");
  const std::string args = "--set scene.end_time_normalised=3.0 --set output.csv_frames=true --set output.interval=0.05";
  const json one = run(1, "examples/verification/dam_break.yaml", args, d / "one");
  const json two = run(2, "examples/verification/dam_break.yaml", args, d / "two");
  const double z1 = last_column(d / "one" / "diagnostics.csv", "front_normalised");
  const double z2 = last_column(d / "two" / "diagnostics.csv", "front_normalised");
  EXPECT_NEAR(last_column(d / "two" / "diagnostics.csv", "time_normalised"), 3.0, 0.01);
  EXPECT_LT(std::abs(z2 - z1) / z1, 0.005) << "front at T = 3: one process " << z1 << ", two " << z2;
  const json four = run(4, "examples/verification/dam_break.yaml", "--set scene.end_time_normalised=3.0", d / "four");
  const double z4 = last_column(d / "four" / "diagnostics.csv", "front_normalised");
  EXPECT_LT(std::abs(z4 - z1) / z1, 0.005) << "front at T = 3: one process " << z1 << ", four " << z4;
  EXPECT_NEAR(four["mass"]["final"].get<double>(), four["mass"]["initial"].get<double>(),
              1e-12 * four["mass"]["initial"].get<double>());
  EXPECT_NEAR(two["mass"]["final"].get<double>(), two["mass"]["initial"].get<double>(),
              1e-12 * two["mass"]["initial"].get<double>());
  EXPECT_GT(two["distribution"]["migrated_particles"].get<double>(), 0.0);
  const std::size_t total = two["particles"]["total"].get<std::size_t>();
  EXPECT_EQ(total, one["particles"]["total"].get<std::size_t>());
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(d / "two" / "frames")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("particles_", 0) == 0 && e.path().extension() == ".csv") {
      std::size_t rows = 0;
      const auto ids = frame(e.path(), &rows);
      EXPECT_EQ(rows, total) << name;        // no particle lost
      EXPECT_EQ(ids.size(), total) << name;  // none twice
      EXPECT_EQ(ids.begin()->first, 0) << name;
      EXPECT_EQ(ids.rbegin()->first, static_cast<long>(total) - 1) << name;
      ++frames;
    }
    if (e.path().extension() == ".pvtu") {  // the pieces' point counts add up to every particle
      const std::string stem = e.path().stem().string();
      std::size_t points = 0;
      for (int r = 0; r < 2; ++r) {
        const std::string piece = read(d / "two" / "frames" / (stem + "_r" + std::to_string(r) + ".vtu"));
        std::smatch m;
        ASSERT_TRUE(std::regex_search(piece, m, std::regex("NumberOfPoints=\"([0-9]+)\""))) << stem;
        points += std::stoul(m[1]);
      }
      EXPECT_EQ(points, total) << stem;
      EXPECT_NE(read(e.path()).find("_r1.vtu"), std::string::npos);
    }
  }
  EXPECT_GT(frames, 3u);
  EXPECT_NE(read(d / "two" / "frames" / "particles.pvd").find(".pvtu"), std::string::npos);
  fs::remove_all(d);
}

// What a distributed run does not do is refused before anything is written, naming the alternatives.
TEST(Distributed, RefusesWhatItCannotDistribute) {
  const fs::path d = temp_dir("refuse");
  const std::string mpi = kMpiexec + " -n 2 --oversubscribe " + TALUS_EXECUTABLE + " run " +
                          TALUS_SOURCE_DIR + "/examples/verification/hydrostatic.yaml --quiet -o ";
  const auto eigen = sh(mpi + (d / "eigen").string());  // the example's solver is eigen
  EXPECT_NE(eigen.status, 0);
  EXPECT_NE(eigen.out.find("solves on one process only"), std::string::npos) << eigen.out;
  EXPECT_NE(eigen.out.find("belos"), std::string::npos) << eigen.out;
  EXPECT_FALSE(fs::exists(d / "eigen" / "summary.json"));
  fs::remove_all(d);
}

// The flagship collapse (a = 1.999, mu(I), 64 across, to rest) on 2 processes against one: the runout within twice
// the run-to-run scatter of single runs at this resolution (the standard deviation 0.046 d_i of the convergence
// study's three realisations, docs/convergence.md: standard error 0.027 x sqrt 3), the final height within 2%, the
// mass to round-off. Measured (2026-12-24): 2.2746 (one process), 2.2307 (two, -1.9%); final height
// 1.1796, 1.1802.
TEST(Distributed, FlagshipRunoutWithinTheRunToRunScatter) {
  const fs::path d = temp_dir("flagship");
  const std::string args =
      "--set pressure_solver.preconditioner=MueLu --set pressure_solver.tolerance=1e-8 --set output.vtk=false";
  const json one = run(1, "examples/collapse/column_collapse.yaml", args, d / "one");
  const json two = run(2, "examples/collapse/column_collapse.yaml", args, d / "two");
  ASSERT_EQ(one["status"], "finished") << one["reason"];
  ASSERT_EQ(two["status"], "finished") << two["reason"];
  const double r1 = one["results"]["runout_normalised"], r2 = two["results"]["runout_normalised"];
  EXPECT_LT(std::abs(r2 - r1), 2 * 0.046) << "runout one process " << r1 << ", two " << r2;
  const double h1 = one["results"]["final_height_normalised"], h2 = two["results"]["final_height_normalised"];
  EXPECT_LT(std::abs(h2 - h1) / h1, 0.02) << "final height one process " << h1 << ", two " << h2;
  EXPECT_NEAR(two["mass"]["final"].get<double>(), two["mass"]["initial"].get<double>(),
              1e-12 * two["mass"]["initial"].get<double>());
  // Multigrid with an exact coarse solve converges independently of how the rows are split; only the smoother's
  // coupling across the cut (Gauss-Seidel within a process, Jacobi between them) changes. A wrong coarse solve
  // (Debian's KLU2 on a multi-process communicator) took 6.7x the iterations, a smoothed coarse level 1.26x.
  const double it1 = one["pressure_solver"]["mean_iterations"], it2 = two["pressure_solver"]["mean_iterations"];
  EXPECT_LT(it2, 1.15 * it1) << "CG iterations per pressure solve: one process " << it1 << ", two " << it2;
  fs::remove_all(d);
}
