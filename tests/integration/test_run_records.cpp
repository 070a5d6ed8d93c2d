// What a run leaves behind, however it stops: --overwrite removes only the files an earlier Talus run listed as its
// own; every stop (finished, not at rest, failed, interrupted, out of space) writes summary.json with its status and
// reason; no state is recorded twice; a non-finite solve is a failure, not a result.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "shell.hpp"

namespace fs = std::filesystem;

namespace {

using talus::testing::Result;
using talus::testing::sh;

std::string talus(const std::string& args) { return std::string("OMP_NUM_THREADS=1 ") + TALUS_EXECUTABLE + " " + args; }

const std::string kCollapse = std::string(TALUS_SOURCE_DIR) + "/examples/collapse/column_collapse.yaml";
const std::string kQuick = " --set scene.resolution=8 --set time.max_steps=3 --quiet";

class RunRecords : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("talus_records_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void write(const fs::path& f, const std::string& text) {
    fs::create_directories(f.parent_path());
    std::ofstream(f) << text;
  }
  static std::string read(const fs::path& f) { return talus::testing::read(f); }
  static nlohmann::json summary(const fs::path& d) { return nlohmann::json::parse(read(d / "summary.json")); }
  fs::path dir_;
};

TEST_F(RunRecords, OverwriteNeverRemovesFilesTalusDidNotWrite) {
  // a folder holding the user's scene file, notes and data
  const fs::path p = dir_ / "p";
  fs::copy_file(kCollapse, p.parent_path() / "tmp.yaml");
  write(p / "notes.txt", "notes");
  write(p / "data" / "x.csv", "1,2");
  fs::rename(dir_ / "tmp.yaml", p / "scene.yaml");
  Result r = sh(talus("run " + (p / "scene.yaml").string() + kQuick + " -o " + p.string() + " --overwrite"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("holds the scene file"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(p / "notes.txt") && fs::exists(p / "data" / "x.csv") && fs::exists(p / "scene.yaml"));
  // the working folder
  r = sh("cd " + p.string() + " && " + talus("run scene.yaml" + kQuick + " -o . --overwrite"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("working folder"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(p / "notes.txt") && fs::exists(p / "scene.yaml"));
  // a foreign summary.json is no proof of a Talus run
  const fs::path q = dir_ / "q";
  write(q / "summary.json", "{}");
  write(q / "notes.txt", "notes");
  r = sh(talus("run " + kCollapse + kQuick + " -o " + q.string() + " --overwrite"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("talus_run.json"), std::string::npos) << r.out;
  EXPECT_EQ(read(q / "summary.json"), "{}");
  // an earlier Talus run with the user's files added: only the run's files are replaced
  const fs::path o = dir_ / "o";
  ASSERT_EQ(sh(talus("run " + kCollapse + kQuick + " -o " + o.string())).status, 0);
  write(o / "notes.txt", "mine");
  write(o / "data" / "y.csv", "3");
  r = sh(talus("run " + kCollapse + kQuick + " -o " + o.string()));
  EXPECT_EQ(r.status, 2) << "an existing result folder is not overwritten without --overwrite: " << r.out;
  r = sh(talus("run " + kCollapse + kQuick + " -o " + o.string() + " --overwrite"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(read(o / "notes.txt"), "mine");
  EXPECT_EQ(read(o / "data" / "y.csv"), "3");
  const auto manifest = nlohmann::json::parse(read(o / "talus_run.json"));
  for (const auto& f : manifest["files"]) EXPECT_TRUE(fs::exists(o / f.get<std::string>())) << f;
  EXPECT_EQ(std::count(manifest["files"].begin(), manifest["files"].end(), "notes.txt"), 0);
}

TEST_F(RunRecords, NoStateIsRecordedTwice) {
  // ends at rest (a diagnostics row at the stop) and at an end time that is a multiple of the frame interval
  for (const std::string& sets : {std::string(" --set scene.resolution=8"),
                                  std::string(" --set scene.resolution=8 --set scene.end_time=0.1 "
                                              "--set output.interval=0.05")}) {
    const fs::path d = dir_ / "d";
    fs::remove_all(d);
    ASSERT_EQ(sh(talus("run " + kCollapse + sets + " --quiet -o " + d.string())).status, 0);
    std::istringstream csv(read(d / "diagnostics.csv"));
    std::string line, previous;
    std::vector<std::string> steps;
    while (std::getline(csv, line)) {
      EXPECT_NE(line, previous) << "diagnostics.csv repeats a row" << sets;
      steps.push_back(line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1));
      previous = line;
    }
    std::sort(steps.begin(), steps.end());
    EXPECT_EQ(std::adjacent_find(steps.begin(), steps.end()), steps.end()) << "a step has two rows" << sets;
    const std::string pvd = read(d / "frames" / "particles.pvd");
    std::vector<std::string> times;
    for (std::size_t at = pvd.find("timestep=\""); at != std::string::npos; at = pvd.find("timestep=\"", at + 1))
      times.push_back(pvd.substr(at + 10, pvd.find('"', at + 10) - at - 10));
    EXPECT_GE(times.size(), 2u);
    EXPECT_EQ(std::adjacent_find(times.begin(), times.end()), times.end()) << "two frames at one time" << sets;
  }
}

TEST_F(RunRecords, ANonFiniteResidualIsAFailure) {
  const Result r = sh(talus("run " + kCollapse + " --set scene.resolution=8 --set scene.density=1e300 --quiet -o " +
                            (dir_ / "n").string()));
  EXPECT_EQ(r.status, 3) << r.out;
  const auto j = summary(dir_ / "n");
  EXPECT_EQ(j["status"], "failed");
  EXPECT_NE(j["reason"].get<std::string>().find("non-finite residual"), std::string::npos) << j["reason"];
  EXPECT_FALSE(j["results_final"].get<bool>());
}

// output.error_estimates: a study's case with the run's configuration (module parameters but the output block and the
// scene's perturbation and seed) gives summary.json's error_estimate and a console line; another resolution matches
// no case and says so; a missing file is a warning, not a failure.
TEST_F(RunRecords, TheSummaryGivesTheStudysErrorEstimateForItsCase) {
  const std::string quick = " --set scene.resolution=8 --set time.max_steps=3 --quiet";
  ASSERT_EQ(sh(talus("run " + kCollapse + quick + " -o " + (dir_ / "a").string())).status, 0);
  nlohmann::json conf = nlohmann::json::object();
  const nlohmann::json first = summary(dir_ / "a");
  for (const auto& [block, m] : first["modules"].items()) {
    if (block == "output") continue;
    nlohmann::json e = {{"parameters", m["parameters"]}};
    if (m.contains("name")) e["name"] = m["name"];
    if (block == "scene") e["parameters"].erase("perturbation"), e["parameters"].erase("seed");
    conf[block] = e;
  }
  nlohmann::json one = nlohmann::json::object(), study = nlohmann::json::object();
  one["configuration"] = conf, one["case"] = "N = 8", one["quantity"] = "runout_normalised", one["mean"] = 1.5;
  one["se"] = 0.01, one["change"] = 0.1, one["f_inf"] = 2.0, one["U"] = 0.1, one["verdict"] = "converging";
  study["study"] = {{"command", "a study"}, {"commit", "abc1234"}, {"date", "2026-12-23"}};
  study["cases"] = nlohmann::json::array({one});
  write(dir_ / "study.json", study.dump());
  const std::string est = " --set output.error_estimates=" + (dir_ / "study.json").string();
  // the same case, another member of its ensemble (perturbation, seed): matched
  const Result r = sh(talus("run " + kCollapse + " --set scene.resolution=8 --set time.max_steps=3 --set "
                            "scene.perturbation=0.02 --set scene.seed=2" + est + " -o " + (dir_ / "b").string()));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto b = summary(dir_ / "b")["error_estimate"];
  EXPECT_EQ(b["case"], "N = 8") << b;
  EXPECT_EQ(b["f_inf"], 2.0);
  EXPECT_EQ(b["study"]["commit"], "abc1234");
  EXPECT_NE(r.out.find("error estimate of runout_normalised at N = 8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("extrapolated 2 ± 0.1 (this resolution -25.0%)"), std::string::npos) << r.out;
  // another resolution: no case
  const Result o = sh(talus("run " + kCollapse + " --set scene.resolution=10 --set time.max_steps=3" + est + " -o " +
                            (dir_ / "c").string()));
  ASSERT_EQ(o.status, 0) << o.out;
  const auto c = summary(dir_ / "c")["error_estimate"];
  EXPECT_TRUE(c["case"].is_null()) << c;
  EXPECT_NE(c["why"].get<std::string>().find("no case of the study"), std::string::npos) << c;
  // a file that is not there: a warning, the run goes on
  const Result m = sh(talus("run " + kCollapse + quick + " --set output.error_estimates=nowhere.json -o " +
                            (dir_ / "d").string()));
  EXPECT_EQ(m.status, 0) << m.out;
  const auto d = summary(dir_ / "d");
  EXPECT_NE(d["warnings"].dump().find("output.error_estimates"), std::string::npos) << d["warnings"];
  EXPECT_TRUE(d["error_estimate"]["case"].is_null());
}

TEST_F(RunRecords, AColumnStillFlowingAtTheEndTimeIsNotAFinalResult) {
  const Result r = sh(talus("run " + kCollapse + " --set scene.resolution=8 --set scene.end_time=0.1 -o " +
                            (dir_ / "f").string()));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: the material had not come to rest"), std::string::npos) << r.out;
  const auto j = summary(dir_ / "f");
  EXPECT_EQ(j["status"], "not_at_rest");
  EXPECT_FALSE(j["results_final"].get<bool>());
  EXPECT_FALSE(j["warnings"].empty());
  // at rest: final
  const auto k = (sh(talus("run " + kCollapse + " --set scene.resolution=8 --quiet -o " + (dir_ / "g").string())),
                  summary(dir_ / "g"));
  EXPECT_EQ(k["status"], "finished");
  EXPECT_TRUE(k["results_final"].get<bool>()) << k["warnings"];
}

TEST_F(RunRecords, SigintFinishesTheStepAndRecordsTheStop) {
  const fs::path d = dir_ / "i";
  const std::string cmd = std::string("env OMP_NUM_THREADS=1 ") + TALUS_EXECUTABLE + " run " + kCollapse +
                          " --set scene.resolution=32 --quiet -o " + d.string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && !fs::exists(d / "diagnostics.csv"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 5) << "the interrupted status has its own exit code";
  const auto j = summary(d);
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_NE(j["reason"].get<std::string>().find("SIGINT"), std::string::npos) << j["reason"];
  EXPECT_GT(j["steps"].get<int>(), 0);
  EXPECT_FALSE(j["results_final"].get<bool>());
}

TEST_F(RunRecords, AFullDiskStillLeavesASummary) {
  // a file-size limit of 64 KiB: the frames do not fit, the summary does
  const fs::path d = dir_ / "s";
  const Result r = sh("ulimit -f 64 && " + talus("run " + kCollapse + " --set scene.resolution=48 --quiet -o " +
                                                  d.string()));
  EXPECT_EQ(r.status, 3) << r.out;
  ASSERT_TRUE(fs::exists(d / "summary.json")) << r.out;
  const auto j = summary(d);
  EXPECT_EQ(j["status"], "failed");
  EXPECT_NE(j["reason"].get<std::string>().find("output could not be written"), std::string::npos) << j["reason"];
  EXPECT_EQ(r.out.find("frames/particles.pvd"), std::string::npos) << "the console claims a file that is not there";
}

TEST_F(RunRecords, ASceneThatCannotFitInMemoryIsRefusedWithTheNumbers) {
  for (const std::string& sets : {std::string(" --set scene.resolution=100000"), std::string(" --set column.width=1e-9"),
                                  std::string(" --set scene.particles=100000000"), std::string(" --set column.height=1e308")}) {
    const Result r = sh(talus("run " + kCollapse + sets + " --quiet -o " + (dir_ / "m").string()));
    EXPECT_EQ(r.status, 2) << sets << ": " << r.out;
    EXPECT_TRUE(r.out.find("GiB are available") != std::string::npos ||
                r.out.find("not a finite number") != std::string::npos)
        << sets << ": " << r.out;
    fs::remove_all(dir_ / "m");
  }
}

}  // namespace
