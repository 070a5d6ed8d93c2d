#include "run_report.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace talus::app {

namespace {

/// summary.json's error_estimate (output.error_estimates): the study's discretisation error at this run's case.
void print_estimate(const nlohmann::json& e) {
  if (e.value("case", nlohmann::json()).is_null()) {
    std::cout << "error estimate: none (" << e.value("why", std::string()) << "; " << e.value("file", std::string())
              << ")\n";
    return;
  }
  const auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; };
  const auto pct = [](double x) {
    std::ostringstream o;
    o << std::showpos << std::fixed << std::setprecision(1) << 100 * x << "%";
    return o.str();
  };
  std::ostringstream o;
  o << std::setprecision(4);
  o << "error estimate of " << e.value("quantity", std::string("?")) << " at " << e.value("case", std::string()) << ": ";
  const double finf = num(e.value("f_inf", nlohmann::json())), u = num(e.value("U", nlohmann::json()));
  const double mean = num(e.value("mean", nlohmann::json())), change = num(e.value("change", nlohmann::json()));
  o << "the study's ensemble mean " << mean;
  if (std::isfinite(finf))
    o << ", extrapolated " << finf << " ± " << u << " (this resolution " << pct(mean / finf - 1) << ")";
  else
    o << ", not extrapolated (" << e.value("verdict", std::string()) << ")";
  if (std::isfinite(change)) o << "; change from half the resolution " << pct(change);
  const auto& st = e.value("study", nlohmann::json::object());
  o << " [" << st.value("command", std::string()) << ", commit " << st.value("commit", std::string("?")) << ", "
    << st.value("date", std::string("?")) << "]";
  std::cout << o.str() << "\n";
}

}  // namespace

void print_results(const std::filesystem::path& summary) {
  std::ifstream in(summary);
  if (!in) return;
  try {
    const auto j = nlohmann::json::parse(in);
    if (!j.contains("results") || j["results"].empty()) return;
    std::cout << "results (" << j["particles"]["material"] << " material particles, " << j["steps"] << " steps, "
              << j["wall_time"]["total"].get<double>() << " s wall time):\n";
    for (const auto& [k, v] : j["results"].items()) std::cout << "  " << k << " = " << v << "\n";
    if (j.contains("error_estimate")) print_estimate(j["error_estimate"]);
  } catch (const std::exception&) {
  }
}

}  // namespace talus::app
