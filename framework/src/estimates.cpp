#include "estimates.hpp"

#include <fstream>

namespace talus::detail {

using json = nlohmann::json;

json configuration(const json& modules) {
  json c = json::object();
  for (const auto& [block, m] : modules.items()) {
    if (block == "output") continue;
    json e = {{"parameters", m.value("parameters", json::object())}};
    if (m.contains("name")) e["name"] = m["name"];
    if (block == "scene") e["parameters"].erase("perturbation"), e["parameters"].erase("seed");
    c[block] = e;
  }
  return json::parse(c.dump());  // as summary.json has it: inf and nan become null
}

ErrorEstimates ErrorEstimates::read(const std::string& path) {
  ErrorEstimates e;
  e.file_ = path;
  std::ifstream in(path);
  try {
    if (in) e.data_ = json::parse(in);
  } catch (const std::exception&) {
    e.data_ = json();
  }
  if (!e.data_.is_object())
    e.problem_ = "output.error_estimates: " + path + " " +
                 (in ? "is not a study's estimates (JSON object)" : "cannot be read") +
                 "; the summary gives no error estimate";
  return e;
}

json ErrorEstimates::lookup(const json& modules) const {
  if (!data_.is_object()) return {{"file", file_}, {"case", nullptr}, {"why", "the file could not be read"}};
  const json mine = configuration(modules);
  for (const auto& e : data_.value("cases", json::array()))
    if (e.value("configuration", json()) == mine) {
      json out = e;
      out.erase("configuration");
      out["file"] = file_;
      out["study"] = data_.value("study", json::object());
      return out;
    }
  return {{"file", file_}, {"case", nullptr},
          {"why", "no case of the study was run with this configuration (resolution, model, time step, ...)"}};
}

}  // namespace talus::detail
