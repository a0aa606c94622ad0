// geometry.* config keys -> Vessel.
#include "wurster/geometry/vessel_config.hpp"

#include <numbers>

namespace wurster::geometry {

SprayCone spray_cone(const config::Config& cfg) {
  const auto n = cfg.get_vec3("geometry.spray_cone.nozzle");
  const auto a = cfg.get_vec3("geometry.spray_cone.axis");
  return SprayCone(Eigen::Vector3d(n[0], n[1], n[2]), Eigen::Vector3d(a[0], a[1], a[2]),
                   cfg.get_double("geometry.spray_cone.height"),
                   cfg.get_double("geometry.spray_cone.half_angle") * std::numbers::pi / 180.0);
}

std::optional<VesselParams> vessel_params(const config::Config& cfg) {
  const std::string& kind = cfg.get_string("geometry.vessel");
  if (kind != "strea1" && kind != "lab_cc") return std::nullopt;
  const std::string pre = "geometry." + kind + ".";
  auto get = [&](const char* k) { return cfg.get_double(pre + k); };
  VesselParams p;
  p.d_e = get("d_e");
  p.d_t = get("d_t");
  p.d_c = get("d_c");
  p.d_b = get("d_b");
  p.d_i = get("d_i");
  p.d_n = get("d_n");
  p.h_e = get("h_e");
  p.h_c = get("h_c");
  p.h_t = get("h_t");
  p.h_0 = get("h_0");
  p.h_d = get("h_d");
  p.h_p = get("h_p");
  p.tube_wall = get("tube_wall");
  p.distributor =
      cfg.get_string(pre + "distributor") == "bowl" ? Distributor::kBowl : Distributor::kFlat;
  p.spray_cone = spray_cone(cfg);
  p.closed_top = cfg.get_bool(pre + "closed_top");
  return p;
}

Vessel build_vessel(const config::Config& cfg) {
  const std::string& kind = cfg.get_string("geometry.vessel");
  if (kind == "stl") {
    return build_stl_vessel(cfg.get_string("geometry.stl.file"),
                            cfg.get_double("geometry.stl.scale"));
  }
  if (auto p = vessel_params(cfg)) return build_wurster_vessel(*p);
  return Vessel{};
}

}  // namespace wurster::geometry
