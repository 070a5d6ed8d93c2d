// The talus command line on good and bad input: clear message, non-zero exit, nothing half-written, results never
// silently overwritten.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status;
  std::string out;
};

/// talus with `args`; `prefix` goes before the command (e.g. a change of user, variables for `env`).
Result run(const std::string& args, const std::string& prefix = "") {
  const std::string cmd = prefix + " env OMP_NUM_THREADS=1 " + TALUS_EXECUTABLE + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int rc = pclose(p);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, out};
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("talus_cli_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write_scene(const fs::path& dir, const std::string& text) {
  fs::path f = dir / "scene.yaml";
  std::ofstream(f) << text;
  return f;
}

const char* kTiny =
    "scene: {type: hydrostatic, width: 0.05, height: 0.05, resolution: 8, end_time: 0.002}\n"
    "output: {interval: 0}\n";

}  // namespace

TEST(Cli, VersionHelpList) {
  Result v = run("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("talus 2."), std::string::npos) << v.out;
  EXPECT_EQ(run("--help").status, 0);
  Result l = run("list");
  EXPECT_EQ(l.status, 0) << l.out;
  for (const char* m : {"cubic_spline", "wendland_c2", "newtonian", "dummy_particles", "free_surface_density", "eigen"})
    EXPECT_NE(l.out.find(m), std::string::npos) << m << "\n" << l.out;
  EXPECT_NE(l.out.find("cubic_spline.so"), std::string::npos) << "modules must come from separate .so files";
}

TEST(Cli, ParamsPrintsAnnotatedYaml) {
  Result r = run("params dummy_particles");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("type: dummy_particles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("layers: 3"), std::string::npos) << r.out;
  Result bad = run("params no_such_module");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("no module named"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("framework/stress"), std::string::npos) << bad.out;
  // every framework block
  for (const char* block : {"sph", "time", "output", "projection", "stress"}) {
    Result f = run(std::string("params ") + block);
    EXPECT_EQ(f.status, 0) << block << "\n" << f.out;
    EXPECT_NE(f.out.find("framework block"), std::string::npos) << block << "\n" << f.out;
  }
  EXPECT_NE(run("params framework/stress").out.find("picard_iterations"), std::string::npos);
  EXPECT_NE(run("params side_wall_friction").out.find("friction_angle"), std::string::npos);
}

TEST(Cli, UnknownCommandAndMissingFile) {
  Result r = run("rnu x.yaml");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("did you mean 'run'"), std::string::npos) << r.out;
  Result m = run("run /nonexistent/scene.yaml");
  EXPECT_NE(m.status, 0);
  EXPECT_NE(m.out.find("cannot read scene file /nonexistent/scene.yaml: it does not exist"), std::string::npos)
      << m.out;
}

TEST(Cli, BadInputNamesKeyAndWritesNothing) {
  const fs::path d = temp_dir("bad");
  const fs::path scene = write_scene(d, std::string(kTiny) + "rheology: {type: newtonian, viscosty: 1}\n");
  Result r = run("run " + scene.string() + " --output " + (d / "out").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("viscosty"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scene.yaml:3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean 'viscosity'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "out")) << "a refused scene must not create its output directory";

  Result unknown = run("run " + scene.string() + " --set rheology.type=mu_q --output " + (d / "out").string());
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.out.find("unknown rheology module 'mu_q'"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("command line (--set rheology.type=mu_q)"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("newtonian"), std::string::npos) << unknown.out;

  Result range = run("run " + write_scene(d, kTiny).string() + " --set boundary.layers=0 --output " + (d / "out").string());
  EXPECT_NE(range.status, 0);
  EXPECT_NE(range.out.find("allowed [1, 10]"), std::string::npos) << range.out;

  // an option that would be silently ignored by the chosen scheme is refused, naming what it needs
  Result ignored = run("run " + write_scene(d, kTiny).string() + " --set scheme.type=isph_coupled --output " +
                       (d / "out").string());
  EXPECT_NE(ignored.status, 0);
  EXPECT_NE(ignored.out.find("needs stress.integration = implicit"), std::string::npos) << ignored.out;
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST(Cli, RunWritesResultsAndRefusesToOverwrite) {
  const fs::path d = temp_dir("run");
  const fs::path scene = write_scene(d, kTiny);
  const fs::path out = d / "out";
  Result r = run("run " + scene.string() + " --quiet --output " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"summary.json", "diagnostics.csv", "scene.yaml", "frames/particles.pvd"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string summary = ss.str();
  for (const char* key : {"\"modules\"", "\"fingerprint\"", "\"parameters\"", "\"wall_time\"", "\"steps\"",
                          "\"simulated_time\"", "\"particles\"", "\"results\""})
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  const auto stamp = fs::last_write_time(out / "summary.json");

  Result again = run("run " + scene.string() + " --quiet --output " + out.string());
  EXPECT_NE(again.status, 0);
  EXPECT_NE(again.out.find("--overwrite"), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(out / "summary.json"), stamp) << "existing results were touched";

  Result ow = run("run " + scene.string() + " --quiet --overwrite --output " + out.string());
  EXPECT_EQ(ow.status, 0) << ow.out;

  // --overwrite never deletes a folder that is not a Talus result directory
  const fs::path other = d / "precious";
  fs::create_directories(other);
  std::ofstream(other / "thesis.tex") << "do not delete";
  Result no = run("run " + scene.string() + " --quiet --overwrite --output " + other.string());
  EXPECT_NE(no.status, 0);
  EXPECT_TRUE(fs::exists(other / "thesis.tex"));
  fs::remove_all(d);
}

TEST(Cli, PlainProgressWhenNotATerminal) {
  const fs::path d = temp_dir("progress");
  Result r = run("run " + write_scene(d, kTiny).string() + " --output " + (d / "out").string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("t = "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << "no bar redraws in a log";
  fs::remove_all(d);
}

namespace {
std::string escape_scene(const std::string& extra) {
  return std::string("plugins: [") + TALUS_TEST_PLUGIN_DIR + "/test_escape.so]\n" +
         "scene: {type: test_escape" + extra + "}\nrheology: {type: newtonian}\noutput: {interval: 0}\n";
}
std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Cli, DetachedParticleLeavingTheDomainIsRemovedAndCounted) {
  const fs::path d = temp_dir("escape");
  const fs::path f = write_scene(d, escape_scene(""));
  Result r = run("run " + f.string() + " --plain --output " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string js = slurp(d / "out" / "summary.json");
  EXPECT_NE(js.find("\"escaped\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"particles\": 1"), std::string::npos) << js;
  EXPECT_NE(js.find("detached particle(s) left the domain and were removed"), std::string::npos) << js;
}

TEST(Cli, EscapeFailStopsTheRunAndAClumpAlwaysStopsIt) {
  const fs::path d = temp_dir("escape_fail");
  Result r = run("run " + write_scene(d, escape_scene("")).string() + " --plain --set sph.escape=fail --output " +
                 (d / "a").string());
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("left the domain"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "a" / "summary.json"));  // what it had written is kept
  r = run("run " + write_scene(d, escape_scene(", with_neighbours: true")).string() + " --plain --output " +
          (d / "b").string());
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("together with its neighbours"), std::string::npos) << r.out;
}

namespace {
std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}
/// As the unprivileged user nobody when this test runs as root (root reads every file and folder); "" if that is
/// not possible.
std::string as_nobody() {
  if (::geteuid() != 0) return " ";
  return std::system("setpriv --help > /dev/null 2>&1") == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups"
                                                              : "";
}
}  // namespace

TEST(Cli, HelpOfEveryCommandAndTheExitCodes) {
  for (const char* cmd : {"run --help", "run -h", "run scene.yaml --help", "compare --help", "params --help",
                          "params -h", "list --help", "list -h"}) {
    Result r = run(cmd);
    EXPECT_EQ(r.status, 0) << cmd << "\n" << r.out;
    const std::string word = std::string(cmd).substr(0, std::string(cmd).find(' '));
    EXPECT_NE(r.out.find("talus " + word), std::string::npos) << cmd << "\n" << r.out;
  }
  EXPECT_NE(run("run --help").out.find("--set"), std::string::npos);
  for (const char* cmd : {"--help", "run --help", "compare --help"}) {
    const std::string out = run(cmd).out;
    EXPECT_NE(out.find("Exit status"), std::string::npos) << cmd << "\n" << out;
    for (const char* code : {"0 ", "2 ", "3 ", "4 "})
      EXPECT_NE(out.find(std::string("  ") + code), std::string::npos) << cmd << ": exit code " << code << "\n" << out;
    if (std::string(cmd) != "compare --help") {
      EXPECT_NE(out.find("  5 "), std::string::npos) << cmd << "\n" << out;
      EXPECT_NE(out.find("interrupted"), std::string::npos) << cmd << "\n" << out;
    }
  }
  Result extra = run("list everything");
  EXPECT_EQ(extra.status, 2) << extra.out;
  EXPECT_NE(extra.out.find("talus list"), std::string::npos) << extra.out;
}

TEST(Cli, OverrideErrorsNameTheCommandLineNotTheSceneFile) {
  const fs::path d = temp_dir("set_errors");
  const fs::path scene = write_scene(d, std::string(kTiny) + "rheology: {type: newtonian}\n");
  const std::string out = " --output " + (d / "out").string();
  for (const char* set : {"scene.resolution=abc", "scene.resolution=2", "scene.resolutoin=8", "rheolgy.type=newtonian",
                          "rheology.type=no_such_law", "rheology=[1, 2]", "kernel.type=cubic_splin",
                          "rheology.viscosity=.inf", "scene.width=1e400"}) {
    Result r = run("run " + scene.string() + " --set '" + set + "'" + out);
    EXPECT_EQ(r.status, 2) << set << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string("command line (--set ") + set + ")"), std::string::npos) << set << "\n" << r.out;
    EXPECT_EQ(r.out.find(scene.string()), std::string::npos) << set << "\n" << r.out;
  }
  for (const char* set : {"rheology.type=", "scene.resolution="}) {
    Result r = run("run " + scene.string() + " --set " + set + out);
    EXPECT_EQ(r.status, 2) << set << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string("command line (--set ") + set + ")"), std::string::npos) << set << "\n" << r.out;
    EXPECT_NE(r.out.find("no value"), std::string::npos) << set << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST(Cli, DuplicateKeysSecondDocumentsAndNonFiniteValuesAreRefused) {
  const fs::path d = temp_dir("duplicates");
  const std::string out = " --output " + (d / "out").string();
  Result two = run("run " + write_scene(d, std::string(kTiny) + "rheology: {type: newtonian}\n" +
                                              "rheology: {type: mu_i}\n").string() + out);
  EXPECT_EQ(two.status, 2) << two.out;
  EXPECT_NE(two.out.find("scene.yaml:3:1 and " + (d / "scene.yaml").string() + ":4:1"), std::string::npos) << two.out;
  Result nested = run("run " + write_scene(d, "scene:\n  type: hydrostatic\n  resolution: 8\n  width: 0.05\n"
                                              "  resolution: 16\n").string() + out);
  EXPECT_EQ(nested.status, 2) << nested.out;
  EXPECT_NE(nested.out.find("scene.yaml:3:3 and"), std::string::npos) << nested.out;
  EXPECT_NE(nested.out.find("'resolution'"), std::string::npos) << nested.out;
  Result docs = run("run " + write_scene(d, std::string(kTiny) + "---\nrheology: {type: newtonian}\n").string() + out);
  EXPECT_EQ(docs.status, 2) << docs.out;
  EXPECT_NE(docs.out.find("scene.yaml:3:1"), std::string::npos) << docs.out;
  for (const char* v : {".inf", "-.inf", ".nan", "1e400"}) {
    Result r = run("run " + write_scene(d, std::string(kTiny) + "rheology: {type: newtonian, viscosity: " + v +
                                               "}\n").string() + out);
    EXPECT_EQ(r.status, 2) << v << "\n" << r.out;
    EXPECT_NE(r.out.find("scene.yaml:3:40"), std::string::npos) << v << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string("rheology.viscosity: value ") + v + " is not a finite number"), std::string::npos)
        << v << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

// `talus run` and `talus list` treat a missing folder, a file and an unreadable folder on TALUS_PLUGIN_PATH alike:
// each is skipped with one warning naming it and why.
TEST(Cli, BadPluginFoldersAreSkippedAlikeByRunAndList) {
  const std::string nobody = as_nobody();
  if (nobody.empty()) GTEST_SKIP() << "runs as root and cannot drop to the user nobody (no setpriv)";
  const fs::path d = temp_dir("plugin_path");
  fs::permissions(d, fs::perms::all);
  fs::create_directories(d / "locked");
  fs::permissions(d / "locked", fs::perms::none);
  std::ofstream(d / "a_file") << "not a folder";
  const fs::path scene = write_scene(d, kTiny);
  const std::string env = nobody + " env TALUS_PLUGIN_PATH=" + (d / "locked").string() + ":" +
                          (d / "missing").string() + ":" + (d / "a_file").string();
  Result list = run("list", env);
  Result go = run("run " + scene.string() + " --quiet --output " + (d / "out").string(), env);
  fs::permissions(d / "locked", fs::perms::owner_all);
  EXPECT_EQ(list.status, 0) << list.out;
  EXPECT_EQ(go.status, 0) << go.out;
  for (const Result* r : {&list, &go}) {
    EXPECT_EQ(r->out.find("filesystem error"), std::string::npos) << r->out;
    EXPECT_EQ(count(r->out, "warning: plug-in folder " + (d / "locked").string() + " "), 1u) << r->out;
    EXPECT_NE(r->out.find("Permission denied"), std::string::npos) << r->out;
    EXPECT_EQ(count(r->out, "warning: plug-in folder " + (d / "missing").string() + " "), 1u) << r->out;
    EXPECT_EQ(count(r->out, "warning: plug-in folder " + (d / "a_file").string() + " "), 1u) << r->out;
  }
  EXPECT_NE(list.out.find("cubic_spline"), std::string::npos) << list.out;
  EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));
  fs::remove_all(d);
}

TEST(Cli, FilesystemProblemsAreSentencesNamingThePath) {
  const fs::path d = temp_dir("fs_errors");
  fs::permissions(d, fs::perms::all);
  const fs::path scene = write_scene(d, kTiny);
  // the scene is a folder
  Result folder = run("run " + d.string());
  EXPECT_EQ(folder.status, 2) << folder.out;
  EXPECT_NE(folder.out.find("cannot read scene file " + d.string() + ": it is a folder"), std::string::npos)
      << folder.out;
  // the output folder cannot be made: a file is in the way
  std::ofstream(d / "a_file") << "in the way";
  Result blocked = run("run " + scene.string() + " --quiet --output " + (d / "a_file" / "out").string());
  EXPECT_NE(blocked.status, 0) << blocked.out;
  EXPECT_EQ(blocked.out.find("filesystem error"), std::string::npos) << blocked.out;
  EXPECT_NE(blocked.out.find((d / "a_file").string()), std::string::npos) << blocked.out;
  EXPECT_NE(blocked.out.find("Not a directory"), std::string::npos) << blocked.out;
  // an unreadable scene file, read by a user other than root
  if (const std::string nobody = as_nobody(); !nobody.empty()) {
    fs::permissions(scene, fs::perms::owner_read | fs::perms::owner_write);
    Result locked = run("run " + scene.string(), nobody);
    EXPECT_EQ(locked.status, 2) << locked.out;
    EXPECT_NE(locked.out.find("cannot read scene file " + scene.string() + ": Permission denied"), std::string::npos)
        << locked.out;
  }
  fs::remove_all(d);
}

// keys that moved are refused with their new spelling and the file:line of the old key
TEST(Cli, MovedKeysNameTheirNewSpelling) {
  const fs::path d = temp_dir("moved");
  const fs::path f = write_scene(d, std::string(kTiny) + "boundary: {type: dummy_particles, free_slip_walls: bed}\n");
  Result r = run("run " + f.string() + " -o " + (d / "out").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("boundary.free_slip_walls is now boundary: {walls: {NAME: free_slip}}"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("scene.yaml:3"), std::string::npos) << r.out;
  // and an unknown wall name lists the scene's walls
  const fs::path g = write_scene(d, std::string(kTiny) + "boundary: {type: dummy_particles, walls: {back: free_slip}}\n");
  r = run("run " + g.string() + " -o " + (d / "out2").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("no wall named 'back'; its walls are: bed, left_wall, right_wall"), std::string::npos) << r.out;
  fs::remove_all(d);
}
