// Registration of the `elastoplastic` plug-in: the one exported function the Talus loader looks for.
#include "elastoplastic.hpp"

#include "talus/plugin.hpp"

TALUS_PLUGIN("elastoplastic", "1.0.0") {
  registry.add<talus::Rheology, talus::rheology::ElastoPlastic>(
      "elastoplastic",
      "elasto-plastic Mohr-Coulomb: hypoelastic deviatoric stress (Jaumann rate) returned onto |s| <= tan(phi) p");
}
