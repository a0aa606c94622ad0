// The computed distributor split from the run config (docs/models/distributor.md): the
// central base and the orifice ring as branches of one plenum.
#include <stdexcept>
#include <string>

#include "wurster/cfd/fv_backend.hpp"
#include "wurster/cfd/porous_screen.hpp"

namespace wurster::cfd {

std::unique_ptr<DistributorSplit> distributor_split_from_config(const config::Config& cfg,
                                                                const DistributorInlets& d) {
  if (cfg.get_string("cfd.fv.distributor.split") != "computed") return nullptr;
  if (d.base_inlet < 0 || d.ring_inlet < 0) {
    throw std::logic_error("distributor: computed split without base and ring inlets");  // a bug
  }
  const double a = cfg.get_double("cfd.fv.distributor.open_area_fraction");
  if (!(a > 0.0 && a < 1.0)) {
    throw config::ConfigError("cfd.fv.distributor.open_area_fraction: must be in (0, 1), got " +
                              std::to_string(a));
  }
  const std::string ring_loss = cfg.get_string("cfd.fv.distributor.ring_loss");
  const double k_ring = ring_loss == "orifice"
                            ? orifice_plate_loss_coefficient(
                                  a, cfg.get_double("cfd.fv.distributor.discharge_coefficient"))
                            : perforated_plate_loss_coefficient(a);
  const bool screen = cfg.get_bool("cfd.fv.screen.enabled") &&
                      cfg.get_string("cfd.fv.screen.placement") == "plenum";
  PlenumBranch base;
  base.area = d.base_area;
  base.loss_coefficient = cfg.get_double("cfd.fv.distributor.central_loss_coefficient");
  base.screen = screen;
  base.screen_model = screen_model(cfg.get_string("cfd.fv.screen.model"));
  base.screen_open_area = cfg.get_double("cfd.fv.screen.open_area_fraction");
  base.screen_aperture = cfg.get_double("cfd.fv.screen.aperture");
  PlenumBranch ring = base;
  ring.area = d.ring_area;
  ring.loss_coefficient = k_ring;
  std::vector<DistributorSplit::Part> parts{{static_cast<std::size_t>(d.base_inlet), base},
                                            {static_cast<std::size_t>(d.ring_inlet), ring}};
  return std::make_unique<DistributorSplit>(std::move(parts), d.base_flow + d.ring_flow,
                                            cfg.get_double("cfd.fv.distributor.relaxation_time"));
}

}  // namespace wurster::cfd
