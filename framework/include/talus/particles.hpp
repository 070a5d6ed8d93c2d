#pragma once
/// Particle storage: structure of arrays. The framework owns every per-particle field and keeps them in one order
/// (re-sorted by cell for memory locality); plug-ins add named fields at set-up and get references to them.
#include <map>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "talus/config.hpp"

namespace talus {

/// What a particle is. Material particles carry the granular medium (or fluid); wall particles are dummy particles of
/// fixed walls and beds; gate particles belong to a moving or removable wall.
enum class Kind : std::uint8_t { material = 0, wall = 1, gate = 2 };
inline bool is_material(Kind k) { return k == Kind::material; }
inline bool is_boundary(Kind k) { return k != Kind::material; }

/// Doubles per element of a per-particle array in a particle record (a Vec kDim, a Mat kDim^2, any scalar 1).
template <class T>
constexpr std::size_t field_components() {
  if constexpr (std::is_same_v<T, Vec>) return kDim;
  else if constexpr (std::is_same_v<T, Mat>) return kDim * kDim;
  else return 1;
}

class CheckpointWriter;
class CheckpointReader;

struct ParticleSet {
  std::vector<Vec> x;            ///< position [m]
  std::vector<Vec> v;            ///< velocity [m/s]
  std::vector<Real> m;           ///< mass [kg per m of depth, 2D]
  std::vector<Real> rho;         ///< density used by the operators (= rest density, incompressible) [kg/m^3]
  std::vector<Real> rho_sum;     ///< summation density sum_b m_b W_ab, for free-surface detection [kg/m^3]
  std::vector<Real> p;           ///< pressure [Pa]
  std::vector<Mat> strain_rate;  ///< shear-rate tensor grad v + grad v^T, eq. 23 [1/s]
  std::vector<Mat> tau;          ///< deviatoric stress [Pa]
  std::vector<Real> eta;         ///< effective viscosity |tau|/|gamma_dot| reported by the rheology [Pa s]
  std::vector<Kind> kind;
  std::vector<std::uint8_t> free_surface;  ///< 1 on free-surface particles (p = 0)
  std::vector<std::int64_t> id;            ///< stable particle id (survives sorting)
  std::vector<std::int32_t> wall_tag;      ///< index of the wall a boundary particle belongs to, -1 for material

  std::size_t size() const { return x.size(); }
  /// Distributed runs: the last `ghosts` particles are copies of other processes' particles (within the kernel support
  /// plus the Verlet skin of this process's own); the first owned() are this process's. One process: no ghosts.
  std::size_t ghosts = 0;
  std::size_t owned() const { return size() - ghosts; }

  /// Named extra fields. `output` marks fields written to the VTK frames.
  std::vector<Real>& add_scalar(const std::string& name, bool output = true);
  std::vector<Vec>& add_vector(const std::string& name, bool output = true);
  std::vector<Real>& scalar(const std::string& name);  ///< throws std::out_of_range naming the field if absent
  std::vector<Vec>& vector(const std::string& name);
  const std::vector<Vec>& vector(const std::string& name) const;
  const std::vector<Real>& scalar(const std::string& name) const;
  bool has_scalar(const std::string& name) const { return scalars_.count(name) != 0; }
  bool has_vector(const std::string& name) const { return vectors_.count(name) != 0; }
  struct ScalarField { std::vector<Real> data; bool output; };
  struct VectorField { std::vector<Vec> data; bool output; };
  const std::map<std::string, ScalarField>& scalars() const { return scalars_; }
  const std::map<std::string, VectorField>& vectors() const { return vectors_; }

  /// Append one particle (all fields get default values; extra fields zero).
  std::size_t add(const Vec& pos, const Vec& vel, Real mass, Real density, Kind k, std::int32_t tag = -1);
  /// Reorder all fields: new[i] = old[perm[i]].
  void permute(std::span<const Index> perm);
  /// Remove every particle with keep[i] == 0.
  void compact(std::span<const std::uint8_t> keep);
  std::size_t count(Kind k) const;  ///< owned particles of kind k
  /// Particle records for moving particles between processes: every field (extra fields included, in name order) of
  /// particle i as record_width() doubles. Processes of one run have the same fields, so their records match.
  /// `extra` false: the built-in fields only (x ... wall_tag), the same for every set.
  std::size_t record_width(bool extra = true) const;
  void pack(std::span<const Index> which, std::vector<double>& out, bool extra = true) const;  ///< appends records
  /// Append particles from records (ids as recorded; the id counter is not advanced).
  void append_records(std::span<const double> records, bool extra = true);
  /// Overwrite particles first, first + 1, ... with records (a ghost refresh).
  void write_records(std::span<const double> records, std::size_t first, bool extra = true);
  std::int64_t next_id() const { return next_id_; }
  /// Every field, the extra fields with their names and output flags, and the next id (checkpoints).
  void save(CheckpointWriter& w) const;
  void load(CheckpointReader& r);

 private:
  std::map<std::string, ScalarField> scalars_;
  std::map<std::string, VectorField> vectors_;
  std::int64_t next_id_ = 0;
};

}  // namespace talus
