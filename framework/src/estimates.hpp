#pragma once
// output.error_estimates: a convergence study's estimates file (scripts/talus-tools converge writes
// docs/convergence_estimates.json) and the case in it that was run with a run's configuration.
#include <nlohmann/json.hpp>
#include <string>

namespace talus::detail {

/// What a study's case is matched on: every module's name and parameters (summary.json's `modules`) but the output
/// block and the scene's perturbation and seed (the members of an ensemble are one case), as written in summary.json
/// (inf and nan as null). scripts/talus_tools/convergence.py's configuration() is the same rule.
nlohmann::json configuration(const nlohmann::json& modules);

class ErrorEstimates {
 public:
  /// Reads the file at `path` (absolute). A missing or unreadable file is not an error: problem() says why.
  static ErrorEstimates read(const std::string& path);
  const std::string& file() const { return file_; }
  /// Empty when the file was read; otherwise a sentence for the run's warnings.
  const std::string& problem() const { return problem_; }
  /// summary.json's error_estimate: the case run with the configuration of `modules`, or why there is none.
  nlohmann::json lookup(const nlohmann::json& modules) const;

 private:
  std::string file_, problem_;
  nlohmann::json data_;
};

}  // namespace talus::detail
