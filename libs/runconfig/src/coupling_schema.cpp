// Config keys of the coupling section.
#include <cmath>
#include <cstdint>
#include <optional>

#include "sections.hpp"
#include "wurster/coupler/mapping_registry.hpp"
#include "wurster/drag/drag_law.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

void add_coupling(Schema& s) {
  drag::DragRegistry registry;
  drag::register_builtin_drag_laws(registry);
  std::vector<std::string> names;
  for (const auto& e : registry.entries()) {
    names.push_back(e.name);
  }
  s.add_choice("coupling.drag.model", "schiller_naumann", names,
               "Drag law (`wurster-drag --list` lists them with their parameters); parameters in "
               "coupling.drag.<model>.*");
  for (const auto& e : registry.entries()) {
    for (const auto& p : e.params) {
      s.add_double("coupling.drag." + e.name + "." + p.name, p.default_value, p.unit, p.doc, p.min,
                   p.max)
          .when = config::When{"coupling.drag.model", e.name};
    }
  }
  // The mapping methods, their docs and parameter blocks: the coupler's table.
  const auto& mappings = coupler::builtin_mappings();
  std::vector<std::string> mapping_names;
  std::string mapping_doc = "Particle-to-grid mapping of solids volume and drag: ";
  for (const auto& m : mappings.entries()) {
    mapping_doc += (mapping_names.empty() ? "" : "; ") + m.name + " = " + m.doc;
    mapping_names.push_back(m.name);
  }
  s.add_choice("coupling.mapping", "pcm", mapping_names, mapping_doc);
  for (const auto& m : mappings.entries()) {
    for (const auto& p : m.params) {
      const std::string key = "coupling." + m.name + "." + p.name;
      const std::optional<double> max =
          std::isinf(p.max) ? std::nullopt : std::optional<double>(p.max);
      auto& spec = p.integer ? s.add_int(key, static_cast<std::int64_t>(p.default_value), p.unit,
                                         p.doc, p.min, max)
                             : s.add_double(key, p.default_value, p.unit, p.doc, p.min, max);
      spec.when = config::When{"coupling.mapping", m.name};
    }
  }
  s.add_choice("coupling.interpolation", "trilinear", {"trilinear", "mapping"},
               "Grid-to-particle interpolation of gas velocity and pressure gradient: trilinear "
               "between cell centres, or mapping = the particle's own mapping weights (then the "
               "momentum the gas loses equals what the particles gain, to round-off)");
  s.add_int3("coupling.coarsening", {1, 1, 1}, "",
             "Fluid cells (grid.cells) per coupling cell in x, y, z: the coupling grid (particle "
             "mesh) is the fluid grid coarsened by these integer factors, each a divisor of its "
             "grid.cells entry; [1, 1, 1] = the fluid grid itself",
             1.0);
  s.add_choice("coupling.coarse_weighting", "uniform", {"uniform", "length_scale"},
               "How a coupling cell's share of a particle is spread over its fluid cells: uniform "
               "= by volume, length_scale = by volume times a hat of one coupling-cell width "
               "around the particle; solid cells and cells across a wall get none");
  s.add_bool("coupling.drag_time_interpolation", false,
             "Interpolate the gas-to-particle force linearly over the DEM substeps, from its "
             "value at the start of the coupling step to the one with the gas extrapolated to "
             "the end (2 u(t) - u(t - dt)); false = held constant over the step");
  s.add_choice("coupling.feedback", "two_way", {"two_way", "one_way"},
               "two_way = the gas feels the particles (gas fraction and drag sent to cfd-node); "
               "one_way = it does not (dilute limit; also measures a particle's self-induced "
               "gas velocity error against the two_way run)");
  s.add_double("coupling.min_gas_fraction", 0.0, "",
               "If > 0, cell gas fractions below it are raised to it (and logged); 0 = never clamp "
               "and stop with an error if a cell overfills",
               0.0, 0.99);
}

void check_coupling(const config::Config& cfg) {
  const auto f = cfg.get_int3("coupling.coarsening");
  const auto n = cfg.get_int3("grid.cells");
  static const char* axis[] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    if (n[d] % f[d] != 0) {
      throw config::ConfigError("coupling.coarsening: " + std::to_string(f[d]) + " in " + axis[d] +
                                " does not divide grid.cells " + std::to_string(n[d]) +
                                " (allowed: a divisor of each grid.cells entry)");
    }
  }
}

}  // namespace wurster::runconfig::sections
