// Regression harness: every example scene and the option sets the tests use, run single-threaded, compared bit for
// bit with the digests in tests/regression/expected.txt: each particle field of the last VTK frame, diagnostics.csv,
// and summary.json without its timings, paths, versions and module parameter echo (the inputs, which change spelling
// when keys move). A changed digest names the case and the field.
//
// Record new digests only at a commit whose physics is the reference (e.g. after a deliberate change of a result,
// with the reason in the commit message):
//   TALUS_REGRESSION_RECORD=1 ctest --test-dir build -L regression
// which rewrites expected.txt in the source tree. Digests are FNV-1a 64 of the raw bytes; the results depend on the
// compiler, its flags and the CPU's libm code path, so a new toolchain may need a re-record at an unchanged commit.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::path(TALUS_SOURCE_DIR) / "tests" / "regression";

struct Case {
  std::string name, scene;
  std::vector<std::string> sets;
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

/// cases.txt: `name | scene file | key=value key=value ...` (values without spaces), '#' comments.
std::vector<Case> load_cases() {
  std::vector<Case> cases;
  std::ifstream in(kDir / "cases.txt");
  for (std::string line; std::getline(in, line);) {
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    std::vector<std::string> part;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, '|');) part.push_back(trim(f));
    if (part.size() < 2) continue;
    Case c{part[0], part[1], {}};
    if (part.size() > 2) {
      std::stringstream sets(part[2]);
      for (std::string kv; sets >> kv;) c.sets.push_back(kv);
    }
    cases.push_back(c);
  }
  return cases;
}

std::uint64_t fnv1a(const char* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  return h;
}
std::string hex(std::uint64_t h) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}
std::string read(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

/// Digest of each DataArray of a VTK XML file with raw appended data (UInt64 byte count + values), by name.
std::map<std::string, std::string> vtu_digests(const std::string& vtu) {
  std::map<std::string, std::string> d;
  const auto marker = vtu.find("<AppendedData encoding=\"raw\">");
  if (marker == std::string::npos) return d;
  const std::size_t base = vtu.find('_', marker) + 1;
  static const std::regex array(R"re(<DataArray[^>]*Name="([^"]+)"[^>]*offset="([0-9]+)")re");
  const std::string head = vtu.substr(0, marker);
  for (auto it = std::sregex_iterator(head.begin(), head.end(), array); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1].str();
    const std::size_t off = base + std::stoull((*it)[2].str());
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, vtu.data() + off, sizeof bytes);
    d[name] = hex(fnv1a(vtu.data() + off + sizeof bytes, bytes));
  }
  return d;
}

/// summary.json without what is not a result of the physics: timings, paths, versions, the echo of the inputs.
std::string summary_digest(const fs::path& f) {
  nlohmann::json j = nlohmann::json::parse(read(f));
  for (const char* k : {"wall_time", "steps_per_second", "particle_steps_per_second", "scene_file", "talus_version",
                        "modules", "error_estimate"})  // error_estimate: the study's numbers, not this run's
    j.erase(k);
  return hex(fnv1a(j.dump().data(), j.dump().size()));
}

std::map<std::string, std::string> digests(const fs::path& out) {
  std::map<std::string, std::string> d;
  d["summary.json"] = summary_digest(out / "summary.json");
  const std::string diag = read(out / "diagnostics.csv");
  d["diagnostics.csv"] = hex(fnv1a(diag.data(), diag.size()));
  fs::path last;
  if (fs::exists(out / "frames"))
    for (const auto& e : fs::directory_iterator(out / "frames"))
      if (e.path().extension() == ".vtu" && (last.empty() || e.path().filename() > last.filename())) last = e.path();
  if (!last.empty())
    for (const auto& [k, v] : vtu_digests(read(last))) d["frame." + k] = v;
  return d;
}

/// expected.txt: `case item digest` per line.
std::map<std::string, std::map<std::string, std::string>> load_expected() {
  std::map<std::string, std::map<std::string, std::string>> e;
  std::ifstream in(kDir / "expected.txt");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string c, item, h;
    if (ss >> c >> item >> h) e[c][item] = h;
  }
  return e;
}

/// Record mode: ctest runs the cases as separate processes, so the file is rewritten under an exclusive flock.
void record(const std::string& name, const std::map<std::string, std::string>& d) {
  const int fd = ::open((kDir / ".expected.lock").c_str(), O_CREAT | O_RDWR, 0644);
  ::flock(fd, LOCK_EX);
  auto e = load_expected();
  e[name] = d;
  std::ofstream out(kDir / "expected.txt");
  out << "# Regression digests (tests/regression/test_regression.cpp): case item FNV-1a-64\n";
  for (const auto& [c, items] : e)
    for (const auto& [k, v] : items) out << c << ' ' << k << ' ' << v << '\n';
  out.close();
  ::flock(fd, LOCK_UN);
  ::close(fd);
}

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Regression : public ::testing::TestWithParam<Case> {};

TEST_P(Regression, Identical) {
  const Case& c = GetParam();
  const fs::path out = fs::temp_directory_path() / ("talus_regression_" + c.name + "_" + std::to_string(getpid()));
  fs::remove_all(out);
  std::string cmd = std::string("OMP_NUM_THREADS=1 ") + TALUS_EXECUTABLE + " run " +
                    (fs::path(TALUS_SOURCE_DIR) / c.scene).string() + " --quiet --output " + out.string();
  for (const auto& s : c.sets) cmd += " --set '" + s + "'";
  cmd += " > " + (out.string() + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(fs::exists(out / "summary.json")) << cmd << "\n" << read(out.string() + ".log");
  (void)rc;
  const auto got = digests(out);
  if (const char* r = std::getenv("TALUS_REGRESSION_RECORD"); r && std::string(r) == "1") {
    record(c.name, got);
  } else {
    const auto all = load_expected();
    const auto it = all.find(c.name);
    ASSERT_NE(it, all.end()) << "no digests recorded for case " << c.name << " (TALUS_REGRESSION_RECORD=1)";
    for (const auto& [k, v] : it->second) {
      const auto g = got.find(k);
      EXPECT_TRUE(g != got.end() && g->second == v)
          << c.name << ": " << k << " " << (g == got.end() ? "missing" : g->second) << ", expected " << v
          << "\n  command: " << cmd;
    }
    for (const auto& [k, v] : got)
      EXPECT_TRUE(it->second.count(k)) << c.name << ": new item " << k << " (not in expected.txt)";
  }
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

INSTANTIATE_TEST_SUITE_P(Cases, Regression, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
