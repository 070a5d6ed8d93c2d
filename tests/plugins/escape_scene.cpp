// A test-only scene for the escape policy (sph.escape): a block of water at rest on a bed, and one detached particle
// flying out of the domain through its open right side.
#include "talus/geometry.hpp"
#include "talus/plugin.hpp"
#include "talus/scene.hpp"

namespace {
class EscapeScene : public talus::Scene {
 public:
  static void declare(talus::ParamDecl& d) {
    d.real("speed", 5.0, "m/s", talus::Range::non_negative(), "speed of the detached particle (+x)")
        .boolean("with_neighbours", false, "send a 3 x 3 clump instead of one particle");
  }
  explicit EscapeScene(const talus::Params& p) : speed_(p.real("speed")), clump_(p.boolean("with_neighbours")) {}
  void build(talus::State& s, std::vector<talus::WallSegment>& walls) override {
    using talus::Vec;
    s.dx = 0.01;
    s.rho0 = 1000;
    s.gravity = Vec(0, 0);  // no gravity: the block stays put, the projectile flies straight
    talus::geometry::fill_rectangle(s.particles, Vec(0, 0), Vec(0.1, 0.1), s.dx, s.rho0);
    const int k = clump_ ? 3 : 1;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j)
        s.particles.add(Vec(0.2 + i * s.dx, 0.05 + j * s.dx), Vec(speed_, 0), s.rho0 * s.dx * s.dx, s.rho0,
                        talus::Kind::material);
    walls.push_back({"bed", Vec(0, 0), Vec(0.1, 0), Vec(0, -1)});
    s.domain.lower = Vec(-0.05, -0.05);
    s.domain.upper = Vec(0.25, 0.2);
  }
  talus::Real end_time() const override { return 0.05; }

 private:
  talus::Real speed_;
  bool clump_;
};
}  // namespace

TALUS_PLUGIN("test_escape", "0.1.0") {
  registry.add<talus::Scene, EscapeScene>("test_escape", "test: a detached particle leaves the domain");
}
