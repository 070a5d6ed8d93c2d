#pragma once
/// Helpers for the validation tests: run `talus run` on an example with --set overrides into a fresh temporary
/// directory (one thread unless asked: OMP_NUM_THREADS in the child's environment) and read summary.json / diagnostics.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace talus::validation {

namespace fs = std::filesystem;

struct Run {
  fs::path dir;
  int exit_code = -1;
  nlohmann::json summary;
  /// diagnostics.csv as columns
  std::map<std::string, std::vector<double>> diagnostics;
  double result(const std::string& key) const {
    const auto& r = summary.at("results");
    if (!r.contains(key) || r.at(key).is_null()) return std::numeric_limits<double>::quiet_NaN();
    return r.at(key).get<double>();
  }
};

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

/// Run example `scene` (path relative to the source tree) with `--set` overrides; `name` names the result folder.
/// Whether the plug-in NAME.so was built (optional ones, e.g. belos without Trilinos, may be absent).
inline bool has_plugin(const std::string& name) {
  return std::filesystem::exists(std::filesystem::path(TALUS_PLUGIN_DIR) / (name + ".so"));
}

/// A CSV file with a header row as columns by header name (each row's values appended to the columns in order).
inline std::map<std::string, std::vector<double>> read_csv_columns(const fs::path& path) {
  std::map<std::string, std::vector<double>> cols;
  std::ifstream csv(path);
  std::string line;
  std::vector<std::string> names;
  if (std::getline(csv, line)) {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) names.push_back(c);
  }
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::size_t k = 0;
    for (std::string c; std::getline(ss, c, ',') && k < names.size(); ++k) cols[names[k]].push_back(std::stod(c));
  }
  return cols;
}

inline Run run_example(const std::string& scene, const std::vector<std::string>& sets, const std::string& name,
                       int threads = 1) {
  Run r;
  r.dir = fs::temp_directory_path() / ("talus_validation_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(r.dir);
  std::string cmd = "OMP_NUM_THREADS=" + std::to_string(threads) + " " + quote(TALUS_EXECUTABLE) + " run " +
                    quote(std::string(TALUS_SOURCE_DIR) + "/" + scene) + " --output " + quote(r.dir.string()) +
                    " --overwrite --quiet";
  for (const auto& s : sets) cmd += " --set " + quote(s);
  cmd += " > " + quote((r.dir.string() + ".log")) + " 2>&1";
  r.exit_code = std::system(cmd.c_str());
  std::ifstream in(r.dir / "summary.json");
  if (in) r.summary = nlohmann::json::parse(in);
  r.diagnostics = read_csv_columns(r.dir / "diagnostics.csv");
  return r;
}

/// What the run printed (stdout and stderr), e.g. to check an error message.
inline std::string log_text(const Run& r) {
  std::ifstream log(r.dir.string() + ".log");
  return {std::istreambuf_iterator<char>(log), std::istreambuf_iterator<char>()};
}

/// The particles of the run's last CSV frame (output.csv_frames = true) as columns by header name; empty without one.
inline std::map<std::string, std::vector<double>> last_csv_frame(const Run& r) {
  std::vector<fs::path> frames;
  if (!fs::exists(r.dir / "frames")) return {};
  for (const auto& e : fs::directory_iterator(r.dir / "frames"))
    if (e.path().extension() == ".csv") frames.push_back(e.path());
  if (frames.empty()) return {};
  std::sort(frames.begin(), frames.end());
  return read_csv_columns(frames.back());
}

inline void remove_run(const Run& r) {
  std::error_code ec;
  fs::remove_all(r.dir, ec);
  fs::remove(r.dir.string() + ".log", ec);
}

}  // namespace talus::validation
