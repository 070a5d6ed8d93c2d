// The driver: modules, the run loop, the output folder, diagnostics.csv and summary.json. The step itself is the
// scheme module's (plugins/scheme_isph: isph, isph_coupled).
#include "talus/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "talus/body_force.hpp"
#include "talus/checkpoint.hpp"
#include "talus/boundary.hpp"
#include "talus/fields.hpp"
#include "talus/halo.hpp"
#include "talus/kernel.hpp"
#include "talus/output.hpp"
#include "talus/plugin.hpp"
#include "talus/pressure_solver.hpp"
#include "talus/rheology.hpp"
#include "talus/scene.hpp"
#include "talus/scheme.hpp"
#include "talus/shifting.hpp"
#include "format.hpp"
#include "interrupt.hpp"
#include "estimates.hpp"
#include "distributed_run.hpp"
#include "run_folder.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace talus {

using detail::fmt;

namespace {

using Clock = std::chrono::steady_clock;

json value_json(const Value& v) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<long long>(&v)) return *i;
  if (auto b = std::get_if<bool>(&v)) return *b;
  if (auto s = std::get_if<std::string>(&v)) return *s;
  if (auto l = std::get_if<std::vector<double>>(&v)) return *l;
  json t = json::object();
  for (const auto& [k, e] : std::get<std::shared_ptr<Table>>(v)->entries) t[k] = value_json(e);
  return t;
}

/// Dotted keys "a.b" -> {"a": {"b": ...}}.
json& at_path(json& j, const std::string& dotted) {
  json* cur = &j;
  std::stringstream ss(dotted);
  for (std::string part; std::getline(ss, part, '.');) cur = &(*cur)[part];
  return *cur;
}

json params_json(const Params& p) {
  json j = json::object();
  for (const auto& [k, v] : p.values()) at_path(j, k) = value_json(v);
  return j;
}

json report_json(const ReportValue& v) {
  return std::visit([](const auto& x) -> json { return x; }, v);
}

}  // namespace

struct Simulation::Impl {
  const SceneInput& input;
  const Registry& registry;
  RunOptions options;

  std::map<std::string, Params> blocks;  // the framework blocks, validated
  std::unique_ptr<Scene> scene;
  std::unique_ptr<Kernel> kernel;
  std::unique_ptr<Rheology> rheology;
  std::unique_ptr<Boundary> boundary;
  std::unique_ptr<FreeSurface> free_surface;
  std::unique_ptr<PressureSolver> solver;
  std::unique_ptr<Shifting> shifting;
  std::unique_ptr<BodyForce> body_force;
  std::unique_ptr<Scheme> scheme;
  std::unique_ptr<Distribution> distribution;
  std::unique_ptr<SchemeContext> context;
  json modules_json = json::object();

  State s;
  StageTimes times;
  Real end_time = 0.0, support = 0.0;
  std::size_t initial_material = 0;
  Real initial_mass = 0.0;
  std::vector<Real> dt_history;
  bool remove_escaped = true;
  std::size_t escaped_particles = 0;
  Real escaped_mass = 0.0;
  std::vector<std::string> escaped_log;

  Impl(const SceneInput& in, const Registry& reg, RunOptions opt) : input(in), registry(reg), options(std::move(opt)) {}

  /// Over several processes: the one that writes the run's files (every process writes its VTK pieces).
  bool distributed() const { return halo::distributed(s); }
  bool root() const { return !distributed() || s.distribution->rank() == 0; }

  template <class Family>
  std::unique_ptr<Family> make(const std::string& block, const std::string& fallback) {
    const std::string type = input.type_of(block, fallback);
    const RegistryEntry& e = registry.find(Family::family, type);
    ParamDecl d;
    e.declare(d);
    Params p = input.validate(block, d, true);
    auto m = registry.create<Family>(type, p);
    modules_json[block] = {{"family", Family::family}, {"name", type},          {"plugin", e.plugin},
                           {"version", e.version},     {"source", e.source},    {"fingerprint", e.fingerprint},
                           {"parameters", params_json(p)}};
    return m;
  }
  const ModuleBlock& module_block(const std::string& name) const {
    for (const auto& b : module_blocks())
      if (b.block == name) return b;
    throw std::logic_error("no module block " + name);
  }
  template <class Family>
  std::unique_ptr<Family> make(const std::string& block) {
    return make<Family>(block, module_block(block).default_type);
  }

  void create_modules() {
    for (const auto& m : moved_keys())
      if (const std::string at = input.location_of(m.block, m.key); !at.empty())
        throw InputError(at + ": " + m.block + "." + m.key + " is now " + m.now);
    std::vector<std::string> allowed{"plugins"};
    for (const auto& b : module_blocks()) allowed.push_back(b.block);
    for (auto& [name, decl] : framework_blocks()) allowed.push_back(name);
    input.check_top_level(allowed);
    for (auto& [name, decl] : framework_blocks()) {
      Params p = input.validate(name, decl, false);
      modules_json[name] = {{"family", "framework"}, {"parameters", params_json(p)}};
      blocks[name] = p;
    }
    distribution = make<Distribution>("distribution");
    s.distribution = distribution.get();
    s.decomposition.imbalance_threshold = distribution->repartition_threshold();
    scene = make<Scene>("scene");
    kernel = make<Kernel>("kernel");
    rheology = make<Rheology>("rheology");
    boundary = make<Boundary>("boundary");
    free_surface = make<FreeSurface>("free_surface");
    solver = make<PressureSolver>("pressure_solver");
    shifting = make<Shifting>("shifting");
    body_force = make<BodyForce>("body_force");
    scheme = make<Scheme>("scheme");
    remove_escaped = blocks.at("sph").string("escape") == "remove_detached";
    if (distributed()) detail::check_distributable(input, registry, *solver, *scheme, options.resume, s);
    context = std::make_unique<SchemeContext>(SchemeContext{
        s, *scene, *kernel, *rheology, *boundary, *free_surface, *solver, *shifting, *body_force, times, 0.0,
        [this](const std::string& name) -> const Params& { return blocks.at(name); },
        [this](Real tolerance) { return second_solver(tolerance); }});
    scheme->setup(*context);
    const std::string estimates_file = blocks.at("output").string("error_estimates");
    if (!estimates_file.empty() && !options.resume) {  // a resumed run takes the path from its checkpoint
      fs::path path = estimates_file;
      if (path.is_relative()) path = fs::absolute(fs::path(input.file()).parent_path() / path);
      read_estimates(path.lexically_normal().string());
    }
  }

  /// Another instance of the scene's pressure solver with its own caches; `tolerance` replaces the solver's own.
  std::unique_ptr<PressureSolver> second_solver(Real tolerance) const {
    const std::string type = input.type_of("pressure_solver", module_block("pressure_solver").default_type);
    ParamDecl d;
    registry.find(PressureSolver::family, type).declare(d);
    Params vp = input.validate("pressure_solver", d, true);
    if (vp.has("tolerance")) vp.set("tolerance", Value(tolerance), true, "stress.solver_tolerance");
    return registry.create<PressureSolver>(type, vp);
  }

  void build() {
    std::vector<WallSegment> walls;
    scene->build(s, walls);
    if (!(s.dx > 0) || !(s.rho0 > 0)) throw RunError("scene '" + scene->name() + "' set no particle spacing/density");
    s.h = blocks.at("sph").real("smoothing_ratio") * s.dx;
    boundary->build(walls, s);
    rheology->setup(s);
    support = kernel->support_radius(s.h);
    const Real t_end = blocks.at("time").real("end_time");
    end_time = t_end > 0 ? t_end : scene->end_time();
    context->end_time = end_time;
    initial_material = s.particles.count(Kind::material);
    for (std::size_t i = 0; i < s.particles.size(); ++i)
      if (is_material(s.particles.kind[i])) initial_mass += s.particles.m[i];
    if (initial_material == 0) throw RunError("scene '" + scene->name() + "' created no material particles");
    scheme->start();
    // distributed: every process made the whole scene; from here on each keeps its subdomain and ghosts
    if (distributed()) halo::redistribute(s, support * (1.0 + blocks.at("sph").real("neighbour_skin")), [] {});
  }

  /// After a step: finite state, and material particles outside the domain removed (detached grains) or a failure.
  void check_state() {
    auto& ps = s.particles;
    const auto& P = s.pairs;
    std::vector<std::uint8_t> keep;
    const Real support2 = support * support;
    // distributed: a process that finds a failure tells the others, so that all stop together with its diagnosis
    std::string failure;
    auto fail = [&](std::string why) {
      if (failure.empty()) failure = std::move(why);
    };
    for (std::size_t i = 0; i < ps.owned() && failure.empty(); ++i) {
      if (!is_material(ps.kind[i])) continue;
      if (!ps.v[i].allFinite() || !ps.x[i].allFinite()) {
        fail("velocity or position is not finite at step " + std::to_string(s.step) + " (t = " + fmt(s.time) +
             " s, particle id " + std::to_string(ps.id[i]) + "): the run diverged");
        break;
      }
      bool outside = false;
      for (int k = 0; k < kDim; ++k)
        outside = outside || (!s.domain.periodic[k] &&
                              (ps.x[i][k] < s.domain.lower[k] - support || ps.x[i][k] > s.domain.upper[k] + support));
      if (!outside) continue;
      // detached: no material neighbour within the kernel support (pairs of this step)
      bool detached = i < P.n();
      for (std::size_t q = detached ? P.offset[i] : 0; detached && q < P.offset[i + 1]; ++q)
        detached = !(is_material(ps.kind[P.j[q]]) && P.r[q] * P.r[q] < support2);
      const std::string where = "particle id " + std::to_string(ps.id[i]) + " left the domain at t = " + fmt(s.time) +
                                " s, position (" + fmt(ps.x[i][0]) + ", " + fmt(ps.x[i][1]) + ") m";
      if (!remove_escaped || !detached) {
        fail(where + (detached ? "" : " together with its neighbours") + ": it crossed a wall or the domain is too small");
        break;
      }
      if (keep.empty()) keep.assign(ps.size(), 1);
      keep[i] = 0;
      ++escaped_particles;
      escaped_mass += ps.m[i];
      if (escaped_log.size() < 20) escaped_log.push_back(where);
    }
    if (distributed()) {  // the lowest rank that failed, or infinity
      const double first = halo::min(s, failure.empty() ? std::numeric_limits<double>::infinity()
                                                         : static_cast<double>(s.distribution->rank()));
      if (std::isfinite(first) && failure.empty())
        failure = "process " + std::to_string(static_cast<int>(first)) + " stopped the run (its diagnosis is in its "
                  "output; the first such process's is printed by it)";
    }
    if (!failure.empty()) throw RunError(failure);
    if (!keep.empty()) {
      ps.compact(keep);
      scheme->particles_changed();
    }
  }

  /// Static/flowing flag per particle for the VTK frames (output.flowing_speed).
  void mark_flowing() {
    const Real vmin = blocks.at("output").real("flowing_speed");
    if (!(vmin > 0.0)) return;
    auto& ps = s.particles;
    auto& f = ps.has_scalar(fields::flowing) ? ps.scalar(fields::flowing) : ps.add_scalar(fields::flowing);
    for (std::size_t i = 0; i < ps.size(); ++i) f[i] = is_material(ps.kind[i]) && ps.v[i].norm() > vmin ? 1.0 : 0.0;
  }

  // ---------------------------------------------------------------------------------------------- diagnostics
  std::vector<std::string> diag_columns() {
    std::vector<std::string> c{"time", "step", "dt", "kinetic_energy", "potential_energy", "max_speed",
                               "free_surface_particles"};
    scheme->diagnostic_columns(c);
    Columns sc;
    scene->diagnostics(halo::gathered(s), sc);
    for (auto& [k, v] : sc) c.push_back(k);
    return c;
  }

  std::vector<double> diag_row() {
    const auto& ps = s.particles;
    double ke = 0, pe = 0, vmax = 0;
    std::size_t nfs = 0;
    for (std::size_t i = 0; i < ps.owned(); ++i) {
      if (!is_material(ps.kind[i])) continue;
      ke += 0.5 * ps.m[i] * ps.v[i].squaredNorm();
      pe -= ps.m[i] * s.gravity.dot(ps.x[i]);
      vmax = std::max(vmax, ps.v[i].norm());
      nfs += ps.free_surface[i];
    }
    if (distributed()) {
      double sums[3] = {ke, pe, static_cast<double>(nfs)};
      s.distribution->sum(sums);
      ke = sums[0], pe = sums[1], nfs = static_cast<std::size_t>(sums[2]), vmax = halo::max(s, vmax);
    }
    std::vector<double> r{s.time, static_cast<double>(s.step), s.dt, ke, pe, vmax, static_cast<double>(nfs)};
    scheme->diagnostic_values(r);
    Columns sc;
    scene->diagnostics(halo::gathered(s), sc);
    for (auto& [k, v] : sc) r.push_back(v);
    return r;
  }

  json summary_json(const std::string& status, const std::string& reason, double wall, const Columns& results) {
    json j;
    j["results_final"] = results_final;
    j["warnings"] = warnings;
    j["talus_version"] = TALUS_VERSION_STRING;
    j["scene_file"] = input.file();
    j["status"] = status;
    j["reason"] = reason;
    j["modules"] = modules_json;
    const auto& ps = s.particles;
    double counts[5] = {double(ps.count(Kind::material)), double(ps.count(Kind::wall)), double(ps.count(Kind::gate)),
                        double(ps.owned()), 0.0};
    for (std::size_t i = 0; i < ps.owned(); ++i)
      if (is_material(ps.kind[i])) counts[4] += ps.m[i];
    if (distributed()) s.distribution->sum(counts);
    const auto total = static_cast<std::size_t>(counts[3]);
    const double mass = counts[4];
    j["particles"] = {{"material", static_cast<std::size_t>(counts[0])},
                      {"wall", static_cast<std::size_t>(counts[1])},
                      {"gate", static_cast<std::size_t>(counts[2])},
                      {"total", total},
                      {"initial_material", initial_material}};
    if (distributed()) j["distribution"] = detail::distribution_json(s);
    j["mass"] = {{"initial", initial_mass}, {"final", mass}};
    j["escaped"] = {{"particles", escaped_particles}, {"mass", escaped_mass},
                    {"mass_fraction", initial_mass > 0 ? escaped_mass / initial_mass : 0.0}, {"first", escaped_log}};
    json bc = json::object();
    for (const auto& [k, v] : boundary->counters()) bc[k] = std::isfinite(v) ? json(v) : json(nullptr);
    j["boundary"] = bc;
    j["discretisation"] = {{"dx", s.dx}, {"h", s.h}, {"rho0", s.rho0}, {"support_radius", support}};
    j["steps"] = s.step;
    j["simulated_time"] = s.time;
    j["end_time"] = end_time;
    json wt = {{"total", wall}};
    for (const auto& [k, v] : times.all()) wt["stages"][k] = v;
    j["wall_time"] = wt;
    j["steps_per_second"] = wall > 0 ? s.step / wall : 0.0;
    j["particle_steps_per_second"] = wall > 0 ? s.step * static_cast<double>(total) / wall : 0.0;
    json dt;
    if (!dt_history.empty()) {
      std::vector<Real> d = dt_history;
      std::sort(d.begin(), d.end());
      dt = {{"min", d.front()}, {"median", d[d.size() / 2]}, {"max", d.back()}};
    }
    dt["binding_limit_counts"] = json::object();
    j["time_step"] = dt;
    Report report;
    scheme->report(report);
    for (const auto& [k, v] : report.entries) at_path(j, k) = report_json(v);
    json r = json::object();
    for (const auto& [k, v] : results) r[k] = std::isfinite(v) ? json(v) : json(nullptr);
    j["results"] = r;
    if (estimates) j["error_estimate"] = estimates->lookup(modules_json);
    return j;
  }

  /// output.error_estimates, resolved against the scene file the run began with (a resumed run: from its checkpoint).
  std::optional<detail::ErrorEstimates> estimates;
  void read_estimates(const std::string& path) {
    estimates = detail::ErrorEstimates::read(path);
    if (!estimates->problem().empty()) warnings.push_back(estimates->problem());
  }

  std::size_t csv_frame_count = 0;
  void write_csv_frame(const fs::path& dir) {
    std::ostringstream o;
    o << "id,kind,x,y,vx,vy,p,rho_sum,free_surface,shear_rate,eta\n" << std::setprecision(9);
    const auto& ps = halo::gathered(s).particles;  // collective
    if (!root()) {
      ++csv_frame_count;
      return;
    }
    for (std::size_t i = 0; i < ps.size(); ++i)
      o << ps.id[i] << ',' << int(ps.kind[i]) << ',' << ps.x[i][0] << ',' << ps.x[i][1] << ',' << ps.v[i][0] << ','
        << ps.v[i][1] << ',' << ps.p[i] << ',' << ps.rho_sum[i] << ',' << int(ps.free_surface[i]) << ','
        << norm2(ps.strain_rate[i]) << ',' << ps.eta[i] << '\n';
    char name[64];
    std::snprintf(name, sizeof name, "particles_%05zu.csv", csv_frame_count++);
    write_file_atomic(dir / "frames" / name, o.str());
  }

  // ------------------------------------------------------------------------------------------------ checkpoints
  static constexpr const char* kCheckpoint = "checkpoint.bin";
  static constexpr std::uint32_t kCheckpointFormat = 2;  // 2: time_step.last with the acceleration, error_estimates
  struct OutputState {
    Real next_frame = 0, next_diag = 0;
    std::size_t frame_step = 0, row_step = 0;
    bool any_frame = false, any_row = false;
  };
  /// The modules as the checkpoint must match them: names, versions, fingerprints and parameters (not file paths).
  std::string modules_signature() const {
    json m = modules_json;
    for (auto& [k, v] : m.items()) v.erase("source");
    m.erase("output");  // output settings may differ on resume
    return m.dump();
  }
  void save_checkpoint(const fs::path& dir, const std::string& stop, const OutputState& o, const VtkSeries* vtk) {
    CheckpointWriter w;
    w.put("format", kCheckpointFormat);
    w.put("talus_version", std::string(TALUS_VERSION_STRING));
    w.put("modules", modules_signature());
    w.put("stop", stop);
    w.put("state.time", s.time), w.put("state.dt", s.dt), w.put("state.step", s.step);
    s.particles.save(w);
    w.put("driver.initial_material", initial_material), w.put("driver.initial_mass", initial_mass);
    w.put("driver.dt_history", dt_history);
    w.put("driver.escaped", escaped_particles), w.put("driver.escaped_mass", escaped_mass);
    w.put("driver.escaped_log", escaped_log);
    w.put("driver.error_estimates", estimates ? estimates->file() : std::string());
    w.put("output.next_frame", o.next_frame), w.put("output.next_diag", o.next_diag);
    w.put("output.frame_step", o.frame_step), w.put("output.row_step", o.row_step);
    w.put("output.any_frame", o.any_frame), w.put("output.any_row", o.any_row);
    w.put("output.csv_frames", csv_frame_count);
    std::vector<double> frame_times;
    std::vector<std::string> frame_files;
    if (vtk)
      for (const auto& [t, f] : vtk->entries()) frame_times.push_back(t), frame_files.push_back(f);
    w.put("output.frame_times", frame_times), w.put("output.frame_files", frame_files);
    boundary->save(w);
    scene->save(w);
    scheme->save(w);
    write_file_atomic(dir / kCheckpoint, w.data());
  }
  /// Read the checkpoint over the freshly built state; returns the output state.
  OutputState load_checkpoint(const fs::path& dir, std::vector<std::pair<double, std::string>>& frames) {
    const fs::path f = dir / kCheckpoint;
    std::ifstream in(f, std::ios::binary);
    if (!in) throw InputError("--resume " + dir.string() + ": no " + kCheckpoint + " there");
    std::ostringstream buf;
    buf << in.rdbuf();
    CheckpointReader r(buf.str());
    OutputState o;
    try {
      if (r.get<std::uint32_t>("format") != kCheckpointFormat)
        throw InputError("--resume: " + f.string() + " has another checkpoint format");
      const std::string version = r.get<std::string>("talus_version");
      const std::string modules = r.get<std::string>("modules");
      if (modules != modules_signature()) {
        const json then = json::parse(modules), now = json::parse(modules_signature());
        std::string differ;
        for (const auto& [k, v] : now.items())
          if (!then.contains(k) || then[k] != v) differ += (differ.empty() ? "" : ", ") + k;
        for (const auto& [k, v] : then.items())
          if (!now.contains(k)) differ += (differ.empty() ? "" : ", ") + k;
        throw InputError("--resume " + dir.string() + ": the checkpoint was written (talus " + version +
                         ") with other modules or parameters in: " + differ + "; a run continues only as it began");
      }
      const std::string stop = r.get<std::string>("stop");
      if (stop != "running" && stop != "interrupted")
        throw InputError("--resume " + dir.string() + ": the run there has ended (" + stop + "); nothing to resume");
      r.get("state.time", s.time), r.get("state.dt", s.dt), r.get("state.step", s.step);
      s.particles.load(r);
      r.get("driver.initial_material", initial_material), r.get("driver.initial_mass", initial_mass);
      r.get("driver.dt_history", dt_history);
      r.get("driver.escaped", escaped_particles), r.get("driver.escaped_mass", escaped_mass);
      r.get("driver.escaped_log", escaped_log);
      if (const auto then = r.get<std::string>("driver.error_estimates"); !then.empty()) read_estimates(then);
      r.get("output.next_frame", o.next_frame), r.get("output.next_diag", o.next_diag);
      r.get("output.frame_step", o.frame_step), r.get("output.row_step", o.row_step);
      r.get("output.any_frame", o.any_frame), r.get("output.any_row", o.any_row);
      r.get("output.csv_frames", csv_frame_count);
      const auto frame_times = r.get<std::vector<double>>("output.frame_times");
      const auto frame_files = r.get<std::vector<std::string>>("output.frame_files");
      for (std::size_t i = 0; i < frame_times.size() && i < frame_files.size(); ++i)
        frames.emplace_back(frame_times[i], frame_files[i]);
      boundary->load(r);
      scene->load(r);
      scheme->load(r);
      if (!r.done()) throw CheckpointError("checkpoint: values left after the scheme's");
    } catch (const CheckpointError& e) {
      throw InputError("--resume " + dir.string() + ": " + e.what());
    }
    return o;
  }
  /// diagnostics.csv of a resumed run: the header and the rows up to the checkpoint's step (rows a killed run wrote
  /// after its last checkpoint are dropped), rewritten atomically.
  void truncate_diagnostics(const fs::path& file, std::size_t step) const {
    std::ifstream in(file);
    std::string line, kept;
    for (bool header = true; std::getline(in, line); header = false) {
      if (!header) {
        const auto a = line.find(','), b = line.find(',', a + 1);
        if (a == std::string::npos || std::stod(line.substr(a + 1, b - a - 1)) > static_cast<double>(step)) continue;
      }
      kept += line + "\n";
    }
    write_file_atomic(file, kept);
  }

  bool results_final = true;
  std::vector<std::string> warnings;

  /// The scene's results from every process's particles, computed (and its files written) by rank 0.
  void scene_results(Columns& results, const fs::path& dir) {
    const State& all = halo::gathered(s);
    if (root()) scene->results(all, results, dir);
  }
  /// SIGINT/SIGTERM received (by any process: all stop after the same step).
  int interrupted() const {
    const int sig = detail::InterruptGuard::received();
    if (!distributed()) return sig;
    return static_cast<int>(halo::max(s, static_cast<double>(sig)));
  }

  RunOutcome run() {
    const auto wall0 = Clock::now();
    fs::path dir = options.output_dir;
    if (dir.empty()) dir = fs::path("results") / fs::path(input.file()).stem();
    const fs::path scene_file = fs::exists(input.file()) ? fs::path(input.file()) : fs::path();
    // distributed: rank 0 owns the folder (and says whether it could make it); the others write only VTK pieces
    std::optional<detail::RunFolder> folder;
    {
      std::string problem;
      try {
        if (root())
          folder.emplace(options.resume ? detail::RunFolder(dir, detail::RunFolder::Resume{})
                                        : detail::RunFolder(dir, options.overwrite, scene_file));
      } catch (const std::exception& e) {
        if (!distributed()) throw;
        problem = e.what();
      }
      if (distributed() && halo::max(s, problem.empty() ? 0.0 : 1.0) > 0.0) {
        if (root()) throw InputError(problem);
        throw InputError("rank 0 could not prepare the output folder " + dir.string());
      }
    }
    const detail::InterruptGuard interrupt;
    if (!options.resume && root())
      write_file_atomic(dir / "scene.yaml",
                        "# scene as run (overrides applied) from " + input.file() + "\n" + input.text());
    std::string status = "completed", reason;
    Columns results;
    std::unique_ptr<VtkSeries> vtk;
    std::unique_ptr<CsvSeries> csv;
    std::unique_ptr<Progress> progress;
    const Params& out = blocks.at("output");
    const bool csv_frames = out.boolean("csv_frames");
    OutputState o;  // the step of the last frame and diagnostics row, the next output times
    auto write_frame = [&] {
      if (o.any_frame && o.frame_step == s.step) return;  // never the same state twice
      if (vtk) mark_flowing(), detail::write_frame(*vtk, s);
      if (csv_frames) write_csv_frame(dir);
      o.frame_step = s.step, o.any_frame = true;
      if (folder) folder->update_manifest();
    };
    auto write_row = [&] {
      if (o.any_row && o.row_step == s.step) return;
      const std::vector<double> row = diag_row();  // collective: every process computes it
      if (csv) csv->row(row);
      o.row_step = s.step, o.any_row = true;
    };
    const Real ck_dt = out.real("checkpoint_interval"), ck_wall = out.real("checkpoint_wall_interval");
    if (distributed() && ((out.given("checkpoint_interval") && ck_dt > 0) ||
                          (out.given("checkpoint_wall_interval") && ck_wall > 0)))
      warnings.push_back("a distributed run writes no checkpoints (output.checkpoint_interval and "
                         "checkpoint_wall_interval are ignored): it cannot be resumed");
    Real next_checkpoint = ck_dt;
    auto last_checkpoint_wall = Clock::now();
    auto checkpoint = [&](const std::string& stop) {
      if (distributed()) return;  // checkpoints are those of one process (docs/distributed.md)
      save_checkpoint(dir, stop, o, vtk.get());
      last_checkpoint_wall = Clock::now();
    };
    bool scene_done = false;
    try {
      build();
      std::vector<std::pair<double, std::string>> frames;
      if (options.resume) o = load_checkpoint(dir, frames);
      if (out.boolean("vtk")) {
        vtk = std::make_unique<VtkSeries>(dir / "frames", "particles");
        vtk->restore(frames);
      }
      if (options.resume) truncate_diagnostics(dir / "diagnostics.csv", o.row_step);
      const std::vector<std::string> columns = diag_columns();  // collective
      if (root()) csv = std::make_unique<CsvSeries>(dir / "diagnostics.csv", columns, options.resume);
      if (!options.quiet && root()) progress = std::make_unique<Progress>(end_time, options.plain_progress);
      const Real frame_dt = out.real("interval");
      const Real diag_dt = out.real("diagnostics_interval");
      Real& next_frame = o.next_frame;
      Real& next_diag = o.next_diag;
      if (!options.resume) {
        next_frame = frame_dt, next_diag = diag_dt;
        while (ck_dt > 0 && next_checkpoint <= s.time) next_checkpoint += ck_dt;
        auto t = times.time("output");
        write_frame();
        write_row();
      } else {
        while (ck_dt > 0 && next_checkpoint <= s.time) next_checkpoint += ck_dt;
      }
      const std::size_t max_steps = static_cast<std::size_t>(blocks.at("time").integer("max_steps"));
      std::string why;
      while (s.time < end_time * (1 - 1e-12)) {
        if (s.step >= max_steps) {
          status = "finished", reason = "time.max_steps reached";
          break;
        }
        scheme->advance();
        dt_history.push_back(s.dt);
        check_state();
        const bool done = scene->finished(halo::gathered(s), why);
        auto t = times.time("output");
        if ((diag_dt > 0 ? s.time >= next_diag : s.step % 10 == 0) || done) {
          write_row();
          if (diag_dt > 0) next_diag += diag_dt * std::max(1.0, std::floor((s.time - next_diag) / diag_dt) + 1);
        }
        if (vtk && frame_dt > 0 && s.time >= next_frame) {
          write_frame();
          next_frame += frame_dt * std::max(1.0, std::floor((s.time - next_frame) / frame_dt) + 1);
        }
        if (progress) progress->update(s.time, s.step, s.dt, scheme->progress());
        if (!done && ((ck_dt > 0 && s.time >= next_checkpoint) ||
                      (ck_wall > 0 && std::chrono::duration<double>(Clock::now() - last_checkpoint_wall).count() >=
                                          ck_wall))) {
          checkpoint("running");
          while (ck_dt > 0 && next_checkpoint <= s.time) next_checkpoint += ck_dt;
        }
        if (done) {
          status = "finished", reason = why, scene_done = true;
          break;
        }
        if (const int sig = interrupted()) {
          status = "interrupted";
          reason = std::string(sig == SIGINT ? "SIGINT" : "SIGTERM") + " received: stopped after step " +
                   std::to_string(s.step) + " (t = " + fmt(s.time) + " s)";
          break;
        }
      }
      if (reason.empty()) reason = "reached end time " + fmt(end_time) + " s";
      // the checkpoint of the stop holds the series as a continuing run has it: without the stop's own records
      checkpoint(status);
      {
        auto t = times.time("output");
        write_row();
        write_frame();
      }
      scene_results(results, dir);
      judge(status, reason, scene_done);
      if (progress) progress->finish(status + ": " + reason);
    } catch (const RunError& e) {
      status = "failed";
      reason = e.what();
      results_final = false;
      if (progress) progress->finish("failed: " + reason);
      try {
        write_row();
        write_frame();  // the state at failure, for diagnosis
      } catch (...) {
      }
      try {
        scene_results(results, dir);
      } catch (...) {
      }
    } catch (const OutputError& e) {  // e.g. the disk is full: the summary, small, may still fit
      status = "failed";
      reason = std::string("output could not be written: ") + e.what();
      results_final = false;
      if (progress) progress->finish("failed: " + reason);
    }
    if (distributed()) {  // every process's escapes (the list of the first ones is rank 0's)
      escaped_particles = static_cast<std::size_t>(halo::sum(s, static_cast<double>(escaped_particles)));
      escaped_mass = halo::sum(s, escaped_mass);
    }
    if (escaped_particles > 0)
      reason += "; " + std::to_string(escaped_particles) +
                " detached particle(s) left the domain and were removed (mass fraction " +
                fmt(initial_mass > 0 ? escaped_mass / initial_mass : 0.0) + ", see escaped in summary.json)";
    const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
    const json summary = summary_json(status, reason, wall, results);  // collective
    if (root()) write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
    if (folder) folder->update_manifest();
    return {status, reason, dir, warnings};
  }

  /// Whether the results are final: a scene whose results need the material at rest and that stopped otherwise, or a
  /// density error above output.density_error_bound, marks them not final (status not_at_rest / a warning).
  void judge(std::string& status, std::string& reason, bool scene_done) {
    if (scene->comes_to_rest() && !scene_done) {
      results_final = false;
      if (status == "completed") {
        status = "not_at_rest";
        reason += " before the material came to rest: the results (runout, profile) are not final";
      }
      warnings.push_back("the material had not come to rest; the scene's results are not final");
    }
    const Real bound = blocks.at("output").real("density_error_bound");
    const Real error = scheme->density_error_mean();
    if (bound > 0 && std::abs(error) > bound) {
      results_final = false;
      warnings.push_back("mean density error " + fmt(100 * error, 3) + "% exceeds output.density_error_bound = " +
                         fmt(100 * bound, 3) + "%: the material compacted or expanded; the results are not final");
    }
  }
};

Simulation::Simulation(const SceneInput& input, const Registry& registry, RunOptions options)
    : impl_(std::make_unique<Impl>(input, registry, std::move(options))) {
  impl_->create_modules();
}
Simulation::~Simulation() = default;
RunOutcome Simulation::run() { return impl_->run(); }

}  // namespace talus
