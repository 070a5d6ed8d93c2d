#include "talus/particles.hpp"

#include "talus/checkpoint.hpp"

#include <stdexcept>
#include <type_traits>

namespace talus {

std::vector<Real>& ParticleSet::add_scalar(const std::string& name, bool output) {
  auto [it, inserted] = scalars_.try_emplace(name, ScalarField{std::vector<Real>(size(), 0.0), output});
  if (!inserted) it->second.output = it->second.output || output;
  return it->second.data;
}

std::vector<Vec>& ParticleSet::add_vector(const std::string& name, bool output) {
  auto [it, inserted] = vectors_.try_emplace(name, VectorField{std::vector<Vec>(size(), Vec::Zero()), output});
  if (!inserted) it->second.output = it->second.output || output;
  return it->second.data;
}

std::vector<Real>& ParticleSet::scalar(const std::string& name) {
  auto it = scalars_.find(name);
  if (it == scalars_.end()) throw std::out_of_range("particle field '" + name + "' does not exist");
  return it->second.data;
}
const std::vector<Real>& ParticleSet::scalar(const std::string& name) const {
  auto it = scalars_.find(name);
  if (it == scalars_.end()) throw std::out_of_range("particle field '" + name + "' does not exist");
  return it->second.data;
}
const std::vector<Vec>& ParticleSet::vector(const std::string& name) const {
  auto it = vectors_.find(name);
  if (it == vectors_.end()) throw std::out_of_range("particle field '" + name + "' does not exist");
  return it->second.data;
}
std::vector<Vec>& ParticleSet::vector(const std::string& name) {
  auto it = vectors_.find(name);
  if (it == vectors_.end()) throw std::out_of_range("particle field '" + name + "' does not exist");
  return it->second.data;
}

std::size_t ParticleSet::add(const Vec& pos, const Vec& vel, Real mass, Real density, Kind k, std::int32_t tag) {
  if (ghosts)
    throw std::logic_error("ParticleSet::add: particles cannot be added to a distributed run once it has ghosts "
                           "(a scene that adds particles during a run runs on one process)");
  x.push_back(pos);
  v.push_back(vel);
  m.push_back(mass);
  rho.push_back(density);
  rho_sum.push_back(density);
  p.push_back(0.0);
  strain_rate.push_back(Mat::Zero());
  tau.push_back(Mat::Zero());
  eta.push_back(0.0);
  kind.push_back(k);
  free_surface.push_back(0);
  id.push_back(next_id_++);
  wall_tag.push_back(tag);
  for (auto& [name, f] : scalars_) f.data.push_back(0.0);
  for (auto& [name, f] : vectors_) f.data.push_back(Vec::Zero());
  return x.size() - 1;
}

namespace {
template <class T>
void apply_perm(std::vector<T>& a, std::span<const Index> perm, std::vector<T>& tmp) {
  tmp.resize(perm.size());
  for (std::size_t i = 0; i < perm.size(); ++i) tmp[i] = a[perm[i]];
  a.swap(tmp);
}
template <class T>
void apply_keep(std::vector<T>& a, std::span<const std::uint8_t> keep) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (keep[i]) a[k++] = a[i];
  a.resize(k);
}
}  // namespace

// Every per-particle array, once: permute and compact visit the same list, so a new field cannot be missed by one.
template <class F>
static void for_each_field(ParticleSet& ps, std::map<std::string, ParticleSet::ScalarField>& sc,
                           std::map<std::string, ParticleSet::VectorField>& vc, F&& f, bool extra = true) {
  f(ps.x), f(ps.v), f(ps.m), f(ps.rho), f(ps.rho_sum), f(ps.p), f(ps.strain_rate), f(ps.tau), f(ps.eta), f(ps.kind),
      f(ps.free_surface), f(ps.id), f(ps.wall_tag);
  if (!extra) return;
  for (auto& [name, field] : sc) f(field.data);
  for (auto& [name, field] : vc) f(field.data);
}

void ParticleSet::permute(std::span<const Index> perm) {
  if (perm.size() != size()) throw std::invalid_argument("ParticleSet::permute: permutation has the wrong size");
  if (ghosts) throw std::logic_error("ParticleSet::permute: reorder before the ghosts are appended");
  for_each_field(*this, scalars_, vectors_, [&](auto& a) {
    std::remove_reference_t<decltype(a)> tmp;
    apply_perm(a, perm, tmp);
  });
}

void ParticleSet::compact(std::span<const std::uint8_t> keep) {
  if (keep.size() != size()) throw std::invalid_argument("ParticleSet::compact: mask has the wrong size");
  std::size_t ghosts_kept = 0;
  for (std::size_t i = owned(); i < size(); ++i) ghosts_kept += keep[i] != 0;
  ghosts = ghosts_kept;
  for_each_field(*this, scalars_, vectors_, [&](auto& a) { apply_keep(a, keep); });
}

void ParticleSet::save(CheckpointWriter& w) const {
  w.put("particles.x", x), w.put("particles.v", v), w.put("particles.m", m), w.put("particles.rho", rho);
  w.put("particles.rho_sum", rho_sum), w.put("particles.p", p), w.put("particles.strain_rate", strain_rate);
  w.put("particles.tau", tau), w.put("particles.eta", eta), w.put("particles.kind", kind);
  w.put("particles.free_surface", free_surface), w.put("particles.id", id), w.put("particles.wall_tag", wall_tag);
  w.put("particles.next_id", next_id_);
  w.put("particles.scalars", static_cast<std::uint64_t>(scalars_.size()));
  for (const auto& [name, f] : scalars_) w.put("name", name), w.put("output", f.output), w.put("data", f.data);
  w.put("particles.vectors", static_cast<std::uint64_t>(vectors_.size()));
  for (const auto& [name, f] : vectors_) w.put("name", name), w.put("output", f.output), w.put("data", f.data);
}

void ParticleSet::load(CheckpointReader& r) {
  r.get("particles.x", x), r.get("particles.v", v), r.get("particles.m", m), r.get("particles.rho", rho);
  r.get("particles.rho_sum", rho_sum), r.get("particles.p", p), r.get("particles.strain_rate", strain_rate);
  r.get("particles.tau", tau), r.get("particles.eta", eta), r.get("particles.kind", kind);
  r.get("particles.free_surface", free_surface), r.get("particles.id", id), r.get("particles.wall_tag", wall_tag);
  r.get("particles.next_id", next_id_);
  scalars_.clear();
  for (auto n = r.get<std::uint64_t>("particles.scalars"); n > 0; --n) {
    const std::string name = r.get<std::string>("name");
    ScalarField& f = scalars_[name];
    r.get("output", f.output), r.get("data", f.data);
  }
  vectors_.clear();
  for (auto n = r.get<std::uint64_t>("particles.vectors"); n > 0; --n) {
    const std::string name = r.get<std::string>("name");
    VectorField& f = vectors_[name];
    r.get("output", f.output), r.get("data", f.data);
  }
}

std::size_t ParticleSet::count(Kind k) const {
  std::size_t c = 0;
  for (std::size_t i = 0; i < owned(); ++i) c += (kind[i] == k);
  return c;
}

namespace {
template <class T>
void put(const T& v, double* out) {
  if constexpr (std::is_same_v<T, Vec> || std::is_same_v<T, Mat>)
    for (Eigen::Index k = 0; k < v.size(); ++k) out[k] = v.data()[k];
  else if constexpr (std::is_enum_v<T>) out[0] = static_cast<double>(static_cast<std::underlying_type_t<T>>(v));
  else out[0] = static_cast<double>(v);
}
template <class T>
void take(const double* in, T& v) {
  if constexpr (std::is_same_v<T, Vec> || std::is_same_v<T, Mat>)
    for (Eigen::Index k = 0; k < v.size(); ++k) v.data()[k] = in[k];
  else if constexpr (std::is_enum_v<T>) v = static_cast<T>(static_cast<std::underlying_type_t<T>>(in[0]));
  else v = static_cast<T>(in[0]);
}
}  // namespace

std::size_t ParticleSet::record_width(bool extra) const {
  std::size_t w = 0;
  for_each_field(
      const_cast<ParticleSet&>(*this), const_cast<ParticleSet*>(this)->scalars_,
      const_cast<ParticleSet*>(this)->vectors_,
      [&](auto& a) { w += field_components<typename std::remove_reference_t<decltype(a)>::value_type>(); }, extra);
  return w;
}

void ParticleSet::pack(std::span<const Index> which, std::vector<double>& out, bool extra) const {
  const std::size_t width = record_width(extra), base = out.size();
  out.resize(base + width * which.size());
  std::size_t offset = 0;  // of the field within a record
  auto& self = const_cast<ParticleSet&>(*this);
  for_each_field(self, self.scalars_, self.vectors_, [&](auto& a) {
    using T = typename std::remove_reference_t<decltype(a)>::value_type;
    for (std::size_t k = 0; k < which.size(); ++k) put<T>(a[which[k]], &out[base + k * width + offset]);
    offset += field_components<T>();
  }, extra);
}

void ParticleSet::write_records(std::span<const double> records, std::size_t first, bool extra) {
  const std::size_t width = record_width(extra), count = width ? records.size() / width : 0;
  if (first + count > size()) throw std::invalid_argument("ParticleSet::write_records: past the last particle");
  std::size_t offset = 0;
  for_each_field(*this, scalars_, vectors_, [&](auto& a) {
    using T = typename std::remove_reference_t<decltype(a)>::value_type;
    for (std::size_t k = 0; k < count; ++k) take<T>(&records[k * width + offset], a[first + k]);
    offset += field_components<T>();
  }, extra);
}

void ParticleSet::append_records(std::span<const double> records, bool extra) {
  const std::size_t width = record_width(extra), count = width ? records.size() / width : 0, first = size();
  for_each_field(*this, scalars_, vectors_, [&](auto& a) { a.resize(first + count); });
  write_records(records, first, extra);
}

}  // namespace talus
