/// Output: atomic file writes, VTK XML frames (.vtu, binary appended data) with a .pvd series, CSV time series and the
/// progress display.
#include "talus/output.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <type_traits>

namespace talus {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------------------------------
// Atomic writes
// ---------------------------------------------------------------------------------------------------------------------

namespace {

[[noreturn]] void fail_write(const fs::path& path, const std::string& what, int err) {
  throw OutputError("cannot write '" + path.string() + "': " + what + ": " + std::strerror(err));
}

/// Closes the descriptor and removes the temporary unless `commit()` was called.
class TemporaryFile {
 public:
  explicit TemporaryFile(fs::path path) : path_(std::move(path)) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(path_.c_str());
  }
  int& fd() { return fd_; }
  const fs::path& path() const { return path_; }
  void commit() { committed_ = true; }

 private:
  fs::path path_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace

void write_file_atomic(const fs::path& path, const std::string& content) {
  if (path.filename().empty()) throw OutputError("cannot write '" + path.string() + "': not a file name");
  // Unique per process and per call, so concurrent writers (threads or processes) never share a temporary.
  static std::atomic<unsigned long> counter{0};
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string tmp_name(1, '.');
  tmp_name += path.filename().string();
  tmp_name += ".tmp." + std::to_string(::getpid()) + '.' + std::to_string(counter.fetch_add(1));
  TemporaryFile tmp(dir / tmp_name);

  tmp.fd() = ::open(tmp.path().c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (tmp.fd() < 0) {
    const int err = errno;
    tmp.commit();  // nothing was created
    fail_write(path, "cannot create temporary '" + tmp.path().string() + "'", err);
  }
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(tmp.fd(), data, left);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      fail_write(path, "write failed", err);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(tmp.fd()) != 0) {
    const int err = errno;
    fail_write(path, "fsync failed", err);
  }
  const int fd = tmp.fd();
  tmp.fd() = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    fail_write(path, "close failed", err);
  }

  std::error_code ec;
  fs::rename(tmp.path(), path, ec);
  if (ec) fail_write(path, "rename of '" + tmp.path().string() + "' failed", ec.value());
  tmp.commit();

  // Make the rename itself durable (best effort: some file systems refuse fsync on a directory).
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

// ---------------------------------------------------------------------------------------------------------------------
// VTK XML UnstructuredGrid, binary appended data
// ---------------------------------------------------------------------------------------------------------------------

namespace {

/// printf into a std::string (format checked by the compiler).
__attribute__((format(printf, 1, 2))) std::string printf_string(const char* fmt, ...) {
  std::va_list args, copy;
  va_start(args, fmt);
  va_copy(copy, args);
  char buf[256];
  const int n = std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  std::string s;
  if (n >= 0 && static_cast<std::size_t>(n) < sizeof buf) {
    s.assign(buf, static_cast<std::size_t>(n));
  } else if (n >= 0) {
    s.resize(static_cast<std::size_t>(n) + 1);
    std::vsnprintf(s.data(), s.size(), fmt, copy);
    s.resize(static_cast<std::size_t>(n));
  }
  va_end(copy);
  return s;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>)
    return "Float64";
  else if constexpr (std::is_same_v<T, float>)
    return "Float32";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "Int32";
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return "UInt8";
  else
    static_assert(sizeof(T) == 0, "no VTK type for T");
}

constexpr const char* kByteOrder = std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
constexpr std::uint8_t kVtkVertex = 1;
constexpr int kVtkComponents = 3;  // VTK points and vectors are always 3D; components beyond kDim are 0

/// Collects the XML DataArray elements of one section and their binary blocks (UInt64 byte count + raw values, in
/// native byte order, which the header declares), with offsets counted from the first byte after the '_' marker.
class AppendedWriter {
 public:
  explicit AppendedWriter(std::size_t n) : n_(n) {}

  /// An array of `components` values per point, value (i, c) given by get(i, c).
  template <class T, class Get>
  void array(std::string& xml, const std::string& name, int components, Get&& get) {
    const std::uint64_t bytes = header<T>(xml, name, components);
    const std::size_t start = data_.size();
    data_.resize(start + bytes);
    char* out = data_.data() + start;
    for (std::size_t i = 0; i < n_; ++i)
      for (int c = 0; c < components; ++c) {
        const T value = get(i, c);
        std::memcpy(out, &value, sizeof(T));
        out += sizeof(T);
      }
  }

  /// A scalar field as it is stored: one block copy.
  template <class T>
  void contiguous(std::string& xml, const std::string& name, const std::vector<T>& v) {
    header<T>(xml, name, 1);
    data_.append(reinterpret_cast<const char*>(v.data()), n_ * sizeof(T));
  }

  template <class V>
  void vectors(std::string& xml, const std::string& name, const std::vector<V>& v) {
    array<Real>(xml, name, kVtkComponents,
                [&v](std::size_t i, int c) { return c < kDim ? static_cast<Real>(v[i][c]) : Real(0); });
  }

  const std::string& data() const { return data_; }

 private:
  /// The DataArray element and the block's byte count; returns the byte count.
  template <class T>
  std::uint64_t header(std::string& xml, const std::string& name, int components) {
    xml += printf_string(
        R"(        <DataArray type="%s" Name="%s" NumberOfComponents="%d" format="appended" offset="%llu"/>)",
        vtk_type<T>(), xml_escape(name).c_str(), components, static_cast<unsigned long long>(data_.size()));
    xml += '\n';
    const std::uint64_t bytes = static_cast<std::uint64_t>(n_) * static_cast<std::uint64_t>(components) * sizeof(T);
    data_.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    return bytes;
  }

  std::size_t n_;
  std::string data_;
};

template <class T>
void check_size(const std::vector<T>& v, std::size_t n, const std::string& name) {
  if (v.size() != n)
    throw std::logic_error("VTK output: particle field '" + name + "' has " + std::to_string(v.size()) +
                           " entries for " + std::to_string(n) + " particles");
}

}  // namespace

VtkSeries::VtkSeries(fs::path dir, std::string basename) : dir_(std::move(dir)), base_(std::move(basename)) {
  if (base_.empty()) throw std::invalid_argument("VtkSeries: empty base name");
  if (!dir_.empty()) fs::create_directories(dir_);
}

std::string VtkSeries::write(const State& state) { return write(state, 0, 1); }

std::string VtkSeries::write(const State& state, int rank, int ranks) {
  const ParticleSet& ps = state.particles;
  const std::size_t n = ps.size();
  check_size(ps.v, n, "v");
  check_size(ps.p, n, "p");
  check_size(ps.rho, n, "rho");
  check_size(ps.rho_sum, n, "rho_sum");
  check_size(ps.kind, n, "kind");
  check_size(ps.free_surface, n, "free_surface");
  check_size(ps.id, n, "id");
  check_size(ps.strain_rate, n, "strain_rate");
  check_size(ps.tau, n, "tau");
  check_size(ps.eta, n, "eta");

  static const char* const builtin[] = {"velocity", "pressure",     "density", "summation_density",
                                        "kind",     "free_surface", "id",      "shear_rate",
                                        "stress",   "eta"};
  auto check_extra = [n](const std::string& name, const auto& data) {
    if (std::find(std::begin(builtin), std::end(builtin), name) != std::end(builtin))
      throw std::logic_error("VTK output: extra particle field '" + name + "' has the name of a built-in output field");
    check_size(data, n, name);
  };
  for (const auto& [name, f] : ps.scalars())
    if (f.output) check_extra(name, f.data);
  for (const auto& [name, f] : ps.vectors())
    if (f.output) check_extra(name, f.data);

  AppendedWriter app(n);
  std::string xml;
  xml.reserve(4096);
  xml += "<?xml version=\"1.0\"?>\n";
  xml += printf_string(R"(<VTKFile type="UnstructuredGrid" version="1.0" byte_order="%s" header_type="UInt64">)",
                       kByteOrder);
  xml += "\n  <UnstructuredGrid>\n";
  xml += "    <FieldData>\n";
  xml += printf_string(
      R"(      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">%.17g</DataArray>)",
      static_cast<double>(state.time));
  xml += '\n';
  xml +=
      printf_string(R"(      <DataArray type="Int64" Name="step" NumberOfTuples="1" format="ascii">%llu</DataArray>)",
                    static_cast<unsigned long long>(state.step));
  xml += "\n    </FieldData>\n";
  xml += printf_string(R"(    <Piece NumberOfPoints="%zu" NumberOfCells="%zu">)", n, n);
  xml += "\n      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
  app.vectors(xml, "velocity", ps.v);
  app.contiguous(xml, "pressure", ps.p);
  app.contiguous(xml, "density", ps.rho);
  app.contiguous(xml, "summation_density", ps.rho_sum);
  app.array<std::uint8_t>(xml, "kind", 1, [&ps](std::size_t i, int) { return static_cast<std::uint8_t>(ps.kind[i]); });
  app.contiguous(xml, "free_surface", ps.free_surface);
  app.contiguous(xml, "id", ps.id);
  app.array<Real>(xml, "shear_rate", 1, [&ps](std::size_t i, int) { return norm2(ps.strain_rate[i]); });
  app.array<Real>(xml, "stress", 1, [&ps](std::size_t i, int) { return norm2(ps.tau[i]); });
  app.contiguous(xml, "eta", ps.eta);
  for (const auto& [name, f] : ps.scalars())
    if (f.output) app.contiguous(xml, name, f.data);
  for (const auto& [name, f] : ps.vectors())
    if (f.output) app.vectors(xml, name, f.data);
  xml += "      </PointData>\n";
  xml += "      <Points>\n";
  app.vectors(xml, "Points", ps.x);
  xml += "      </Points>\n";
  xml += "      <Cells>\n";
  app.array<std::int64_t>(xml, "connectivity", 1, [](std::size_t i, int) { return static_cast<std::int64_t>(i); });
  app.array<std::int64_t>(xml, "offsets", 1, [](std::size_t i, int) { return static_cast<std::int64_t>(i + 1); });
  app.array<std::uint8_t>(xml, "types", 1, [](std::size_t, int) { return kVtkVertex; });
  xml += "      </Cells>\n";
  xml += "    </Piece>\n";
  xml += "  </UnstructuredGrid>\n";
  xml += "  <AppendedData encoding=\"raw\">\n   _";

  std::string content;
  content.reserve(xml.size() + app.data().size() + 64);
  content += xml;
  content += app.data();
  content += "\n  </AppendedData>\n</VTKFile>\n";

  const std::string frame = printf_string("%s_%05zu", base_.c_str(), entries_.size());
  // one process: the frame is one .vtu; several: each writes its piece, rank 0 the .pvtu that lists them
  const std::string name = ranks > 1 ? printf_string("%s_r%d.vtu", frame.c_str(), rank) : frame + ".vtu";
  const fs::path file = dir_ / name;
  write_file_atomic(file, content);
  if (ranks > 1) {
    const std::string collection = frame + ".pvtu";
    entries_.emplace_back(static_cast<double>(state.time), collection);
    if (rank != 0) return file.string();
    // the parallel file declares every array as the pieces have it (the same fields on every process)
    std::string pvtu = "<?xml version=\"1.0\"?>\n";
    pvtu += printf_string(R"(<VTKFile type="PUnstructuredGrid" version="1.0" byte_order="%s" header_type="UInt64">)",
                          kByteOrder);
    pvtu += "\n  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
    std::string points;
    for (std::size_t at = xml.find("<DataArray type="); at != std::string::npos; at = xml.find("<DataArray type=", at + 1)) {
      const std::size_t end = xml.find(" format=", at);
      const std::string decl = "<PDataArray" + xml.substr(at + 10, end - at - 10) + "/>";
      if (decl.find("Name=\"TimeValue\"") != std::string::npos || decl.find("Name=\"step\"") != std::string::npos ||
          decl.find("Name=\"connectivity\"") != std::string::npos || decl.find("Name=\"offsets\"") != std::string::npos ||
          decl.find("Name=\"types\"") != std::string::npos)
        continue;
      if (decl.find("Name=\"Points\"") != std::string::npos) points = decl;
      else pvtu += "      " + decl + "\n";
    }
    pvtu += "    </PPointData>\n    <PPoints>\n      " + points + "\n    </PPoints>\n";
    for (int r = 0; r < ranks; ++r)
      pvtu += printf_string(R"(    <Piece Source="%s_r%d.vtu"/>)", xml_escape(frame).c_str(), r) + "\n";
    pvtu += "  </PUnstructuredGrid>\n</VTKFile>\n";
    write_file_atomic(dir_ / collection, pvtu);
  } else {
    entries_.emplace_back(static_cast<double>(state.time), name);
  }

  // The series is rewritten whole after every frame, so it always lists exactly the frames that exist.
  std::string pvd;
  pvd += "<?xml version=\"1.0\"?>\n";
  pvd += printf_string(R"(<VTKFile type="Collection" version="1.0" byte_order="%s">)", kByteOrder);
  pvd += "\n  <Collection>\n";
  for (const auto& [t, f] : entries_) {
    pvd += printf_string(R"(    <DataSet timestep="%.17g" group="" part="0" file="%s"/>)", t, xml_escape(f).c_str());
    pvd += '\n';
  }
  pvd += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(dir_ / (base_ + ".pvd"), pvd);
  return file.string();
}

// ---------------------------------------------------------------------------------------------------------------------
// CSV time series
// ---------------------------------------------------------------------------------------------------------------------

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

}  // namespace

CsvSeries::CsvSeries(const fs::path& path, std::vector<std::string> columns, bool append)
    : columns_(std::move(columns)) {
  if (columns_.empty()) throw std::invalid_argument("CsvSeries '" + path.string() + "': no columns");
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  errno = 0;
  out_.open(path, append ? std::ios::out | std::ios::app : std::ios::out | std::ios::trunc);
  if (!out_) {
    const int err = errno;
    throw OutputError("cannot open '" + path.string() +
                             "' for writing: " + (err != 0 ? std::strerror(err) : "unknown error"));
  }
  if (append) return;
  for (std::size_t k = 0; k < columns_.size(); ++k) out_ << (k ? "," : "") << csv_field(columns_[k]);
  out_ << '\n' << std::flush;
  if (!out_) throw OutputError("cannot write the header of '" + path.string() + "'");
}

void CsvSeries::row(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("CsvSeries: row of " + std::to_string(values.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  std::string line;
  line.reserve(values.size() * 18);
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k) line += ',';
    line += printf_string("%.10g", values[k]);
  }
  line += '\n';
  out_ << line << std::flush;  // one write per row: a crash can only cut the row being written
  if (!out_) throw OutputError("CsvSeries: write failed (disk full?)");
}

// ---------------------------------------------------------------------------------------------------------------------
// Progress
// ---------------------------------------------------------------------------------------------------------------------

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// Wall-clock duration as m:ss or h:mm:ss.
std::string clock_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const auto total = static_cast<long long>(std::llround(s));
  const long long h = total / 3600, m = (total / 60) % 60, sec = total % 60;
  return h > 0 ? printf_string("%lld:%02lld:%02lld", h, m, sec) : printf_string("%lld:%02lld", m, sec);
}

int terminal_columns() {
  winsize ws{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

void put(const std::string& s) {
  std::fwrite(s.data(), 1, s.size(), stderr);
  std::fflush(stderr);
}

}  // namespace

struct Progress::Impl {
  double end_time;
  double log_interval;
  bool bar;  ///< single redrawn line on a terminal
  Clock::time_point start = Clock::now();
  Clock::time_point last_output{};
  bool started = false;    ///< a first update was seen (reference point of the ETA)
  bool line_open = false;  ///< a bar is on screen without its newline
  bool finished = false;
  double t0 = 0.0;  ///< simulated time of the first update
  Clock::time_point wall0{};
  std::size_t last_length = 0;
  int time_precision = 4;
  struct Update {
    double time;
    std::size_t step;
    double dt;
    std::string extra;
  };
  std::optional<Update> pending;  ///< last update not drawn because of the redraw limit

  double fraction(double t) const {
    if (!(end_time > 0)) return 1.0;
    return std::clamp(t / end_time, 0.0, 1.0);
  }
  /// Remaining wall time from the wall time spent per simulated second since the first update.
  double eta(double t, Clock::time_point now) const {
    const double remaining = end_time - t;
    if (!(remaining > 0)) return 0.0;
    const double sim = t - t0, wall = seconds(now - wall0);
    if (!(sim > 0) || !(wall > 0)) return -1.0;  // unknown yet
    return remaining * wall / sim;
  }

  void draw_bar(double time, std::size_t step, double dt, const std::string& extra, Clock::time_point now) {
    constexpr int width = 10;
    const double f = fraction(time);
    const int filled = static_cast<int>(std::floor(width * f));
    std::string line(1, '[');
    line.append(static_cast<std::size_t>(filled), '#').append(static_cast<std::size_t>(width - filled), '.') += ']';
    line +=
        printf_string(" %3d%%  t = %.*f / %.*f s  step %zu  dt %.1e s  ETA %s", static_cast<int>(std::floor(100.0 * f)),
                      time_precision, time, time_precision, end_time, step, dt, clock_text(eta(time, now)).c_str());
    if (!extra.empty()) line += "  " + extra;
    // Never wrap: a wrapped line cannot be redrawn with '\r'.
    const auto cols = static_cast<std::size_t>(std::max(terminal_columns() - 1, 10));
    if (line.size() > cols) line.resize(cols);
    const std::size_t length = line.size();
    if (length < last_length) line += std::string(last_length - length, ' ');  // erase the longer previous line
    last_length = length;
    put("\r" + line);
    line_open = true;
  }

  void log_line(double time, std::size_t step, double dt, const std::string& extra, Clock::time_point now) const {
    std::string line = printf_string("t = %.*f s (%d%%), step %zu, dt %.3g s, elapsed %s, ETA %s", time_precision, time,
                                     static_cast<int>(std::floor(100.0 * fraction(time))), step, dt,
                                     clock_text(seconds(now - start)).c_str(), clock_text(eta(time, now)).c_str());
    if (!extra.empty()) line += ", " + extra;
    put(line + "\n");
  }
};

Progress::Progress(double end_time, bool force_plain, double log_interval_s) : impl_(std::make_unique<Impl>()) {
  impl_->end_time = end_time;
  impl_->log_interval = log_interval_s;
  impl_->bar = !force_plain && ::isatty(STDERR_FILENO) == 1;
  // Four significant digits of the end time: 0.7500, 12.50, 0.001000.
  if (end_time > 0 && std::isfinite(end_time))
    impl_->time_precision = std::clamp(3 - static_cast<int>(std::floor(std::log10(end_time))), 0, 9);
}

Progress::~Progress() {
  if (impl_ && impl_->line_open) put("\n");
}

void Progress::update(double time, std::size_t step, double dt, const std::string& extra) {
  Impl& s = *impl_;
  if (s.finished) return;
  const auto now = Clock::now();
  if (!s.started) {
    s.started = true;
    s.t0 = time;
    s.wall0 = now;
  } else if (seconds(now - s.last_output) < (s.bar ? 0.1 : s.log_interval)) {
    if (s.bar) s.pending = {time, step, dt, extra};  // drawn by finish() if nothing newer is
    return;
  }
  s.last_output = now;
  s.pending.reset();
  if (s.bar)
    s.draw_bar(time, step, dt, extra, now);
  else
    s.log_line(time, step, dt, extra, now);
}

void Progress::finish(const std::string& message) {
  Impl& s = *impl_;
  if (s.finished) return;
  if (s.bar && s.pending) s.draw_bar(s.pending->time, s.pending->step, s.pending->dt, s.pending->extra, Clock::now());
  if (s.line_open) put("\n");
  s.line_open = false;
  s.finished = true;
  if (!message.empty()) put(message + "\n");
}

}  // namespace talus
