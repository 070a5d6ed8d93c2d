#pragma once
/// Output: VTK XML frames with a .pvd series, a CSV diagnostics time series, and atomic file writes.
#include <filesystem>
#include <stdexcept>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "talus/state.hpp"

namespace talus {

/// Write `content` to `path` atomically: a temporary file in the same folder, flushed, then renamed over `path`.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// A file could not be written (no space, no permission, file-size limit): the message names the file and the cause.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// VTK XML UnstructuredGrid (.vtu) of the particles (vertices), one file per frame, plus the .pvd series
/// (rewritten atomically after each frame). Fields: velocity, pressure, density, summation density, kind,
/// free_surface, id, strain-rate norm, stress norm, effective viscosity and every extra field marked for output.
class VtkSeries {
 public:
  VtkSeries(std::filesystem::path dir, std::string basename);
  /// Write frame number `frame` at simulated time `time`; returns the file name.
  std::string write(const State& state);
  /// A distributed run: every process writes its piece `<base>_<frame>_r<rank>.vtu` (its owned particles: pass a
  /// state without ghosts), rank 0 also `<base>_<frame>.pvtu` listing the pieces; the .pvd series lists the .pvtu
  /// files, so ParaView opens a distributed run as a serial one. Collective in the sense that every process calls it.
  std::string write(const State& state, int rank, int ranks);
  std::size_t frames() const { return entries_.size(); }
  /// The frames written so far (time, file name): a resumed run continues the series from them.
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }
  void restore(std::vector<std::pair<double, std::string>> entries) { entries_ = std::move(entries); }

 private:
  std::filesystem::path dir_;
  std::string base_;
  std::vector<std::pair<double, std::string>> entries_;
};

/// CSV time series with a fixed header; each row is appended and flushed, so an interrupted run keeps every complete
/// row (the file is line-buffered text; a partial last line can only come from a crash inside one write).
class CsvSeries {
 public:
  /// `append`: continue an existing file (its header is already there), e.g. a resumed run.
  CsvSeries(const std::filesystem::path& path, std::vector<std::string> columns, bool append = false);
  void row(const std::vector<double>& values);
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::ofstream out_;
  std::vector<std::string> columns_;
};

/// Progress display: a bar with simulated time, steps, dt and ETA on a terminal; periodic one-line log entries
/// otherwise (every `log_interval_s` of wall time).
class Progress {
 public:
  Progress(double end_time, bool force_plain = false, double log_interval_s = 10.0);
  ~Progress();
  void update(double time, std::size_t step, double dt, const std::string& extra = "");
  void finish(const std::string& message);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace talus
