// Config keys of the drying section.
#include "sections.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

void add_drying(Schema& s) {
  s.add_bool("drying.enabled", false, "Start the drying-node and exchange heat with the particles");
  s.add_choice("drying.model", "lumped_heat", {"lumped_heat"},
               "Per-particle model: lumped_heat = pellet temperature from convective heat "
               "transfer (Ranz-Marshall), no liquid yet");
  s.add_double("drying.initial_temperature", 293.15, "K", "Initial pellet temperature", 0.0);
  s.add_double("drying.heat_capacity", 1250.0, "J/(kg K)",
               "Pellet specific heat capacity (MCC, order of magnitude; not confirmed)", 0.0);
}

void check_drying(const config::Config& /*cfg*/) {}

}  // namespace wurster::runconfig::sections
