#pragma once
// talus run's console report after a run: the scene's results and the convergence study's error estimate.
#include <filesystem>

namespace talus::app {

/// The scene's results from summary.json, one per line (e.g. runout next to the Lube et al. law), and its
/// error_estimate (output.error_estimates) when it has one. Prints nothing for a missing or unreadable summary.
void print_results(const std::filesystem::path& summary);

}  // namespace talus::app
