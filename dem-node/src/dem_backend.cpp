// The registry of DEM backends (dem.backend) and the native one (docs/dem-backends.md).
#include "wurster/dem/dem_backend.hpp"

#include <string>

#include "wurster/dem/dem_checkpoint.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/liggghts_input.hpp"
#ifdef WURSTER_HAVE_LIGGGHTS
#include "liggghts/liggghts_backend.hpp"
#endif

namespace wurster::dem {

std::vector<std::string> NativeBackend::checkpoint(const std::filesystem::path& dir) {
  save_dem_state(*solver_, dir / "dem.state");
  return {"dem.state"};
}

void NativeBackend::restore(const std::filesystem::path& dir) {
  load_dem_state(*solver_, dir / "dem.state");
}

std::string NativeBackend::summary(std::uint64_t advances) const {
  const std::uint64_t builds = solver_->neighbour_builds() - builds_at_0_;
  return std::to_string(builds) + " neighbour builds in " + std::to_string(advances) +
         " advances (" +
         std::to_string(static_cast<double>(builds) / static_cast<double>(advances)) +
         " per coupling step), " + std::to_string(solver_->neighbour_pairs()) + " listed pairs";
}

bool have_liggghts() {
#ifdef WURSTER_HAVE_LIGGGHTS
  return true;
#else
  return false;
#endif
}

const std::vector<DemBackendInfo>& dem_backends() {
  static const std::vector<DemBackendInfo> backends = {
      {"native",
       "Wurster's own DEM (dem_solver.hpp): every dem.* key",
       {"dem."},
       [](const config::Config& cfg) -> std::unique_ptr<DemBackend> {
         return std::make_unique<NativeBackend>(make_solver(cfg));
       }},
      {"liggghts",
       "LIGGGHTS 3.8 as a library (Debian libliggghts-dev): Hertz-Mindlin with history, "
       "Coulomb friction, cdt/epsd rolling, mesh walls from the vessel's STL "
       "(docs/dem-backends.md)",
       {"gravity",
        "run.coupling_dt",
        "geometry.",
        "dem.substeps",
        "dem.insertion.",
        "dem.particle.",
        "dem.floor.enabled",
        "dem.floor.z",
        "dem.floor.restitution",
        "dem.box.",
        "dem.cylinder.",
        "dem.wall.",
        "dem.contact.normal",
        "dem.contact.damping",
        "dem.contact.tangential",
        "dem.contact.rolling",
        "dem.contact.particle_particle.",
        "dem.contact.particle_wall.",
        "dem.neighbor.skin",
        "dem.max_impact_speed",
        "dem.liggghts."},
       [](const config::Config& cfg) -> std::unique_ptr<DemBackend> {
#ifdef WURSTER_HAVE_LIGGGHTS
         return make_liggghts_backend(cfg);
#else
         (void)cfg;
         throw config::ConfigError(
             "dem.backend: 'liggghts': this dem-node was built without LIGGGHTS "
             "(libliggghts-dev was not found at build time; install it and rebuild, "
             "docs/dem-backends.md)");
#endif
       }}};
  return backends;
}

namespace {

const DemBackendInfo& backend_of(const config::Config& cfg) {
  const std::string& name = cfg.get_string("dem.backend");
  for (const auto& b : dem_backends()) {
    if (b.name == name) {
      return b;
    }
  }
  // The schema's choice list and the registry are the same names (a test checks it).
  throw config::ConfigError("dem.backend: '" + name + "' is not a registered backend");
}

}  // namespace

std::unique_ptr<DemBackend> make_backend(const config::Config& cfg) {
  return backend_of(cfg).make(cfg);
}

void check_backend(const config::Config& cfg) {
  if (backend_of(cfg).name == "liggghts") {
    check_liggghts_config(cfg);
    if (!have_liggghts()) {
      (void)make_backend(cfg);  // throws the ConfigError saying it was not built
    }
  }
}

}  // namespace wurster::dem
