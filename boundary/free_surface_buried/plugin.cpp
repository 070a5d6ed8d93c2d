#include "free_surface_buried.hpp"
#include "talus/plugin.hpp"

TALUS_PLUGIN("free_surface_buried", "1.0.0") {
  registry.add<talus::FreeSurface, talus::boundary::FreeSurfaceBuried>(
      "free_surface_buried", "rho_sum < beta rho0 (eq. 24) except candidates buried in the material");
}
