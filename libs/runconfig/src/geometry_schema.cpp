// Config keys of the geometry section: one description of the vessel for dem-node (walls),
// cfd-node (blocked faces, inlets) and analysis (regions). The dimensions are the symbols
// of docs/cases.md, Geometry with the table's values as defaults; libs/geometry builds
// the vessel from them (wurster_geometry_config: build_vessel).
#include <cmath>
#include <sstream>

#include "sections.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

namespace {

// One dimension: key name (the table's symbol, lower case), doc, STREA-1 and LAB CC values.
struct Dimension {
  const char* key;
  const char* doc;
  double strea1;
  double lab_cc;
  bool positive;  // must be > 0 (else >= 0)
};

// Lengths in m. LAB CC has no bowl (D_b, H_d, H_0 = 0) and its nozzle size is not in the
// source (5 mm assumed, as STREA-1).
constexpr Dimension kDimensions[] = {
    {"d_e", "D_e: diameter of the expansion chamber (top)", 0.250, 0.250, true},
    {"d_t", "D_t: external diameter of the Wurster tube", 0.050, 0.050, true},
    {"d_c", "D_c: upper diameter of the distributor plate (bottom of the cone)", 0.114, 0.100,
     true},
    {"d_b", "D_b: external diameter of the flat base of the bowl distributor (bowl only)", 0.052,
     0.0, false},
    {"d_i", "D_i: internal diameter of the base (central hole holding the nozzle)", 0.012, 0.016,
     false},
    {"d_n", "D_n: nozzle orifice diameter (LAB CC: not in the source, 5 mm assumed)", 0.005, 0.005,
     false},
    {"h_e", "H_e: height of the expansion chamber (cylinder on top of the cone)", 0.160, 0.730,
     true},
    {"h_c", "H_c: height of the truncated cone", 0.220, 0.330, true},
    {"h_t", "H_t: Wurster tube length", 0.150, 0.060, true},
    {"h_0", "H_0: height from the distributor base to the bottom of the cone (connection)", 0.020,
     0.0, false},
    {"h_d", "H_d: height of the bowl distributor (its rim, at D_c; bowl only)", 0.017, 0.0, false},
    {"h_p", "H_p: partition gap, distributor to the tube's lower edge", 0.015, 0.020, true},
};

constexpr const char* kCases[] = {"strea1", "lab_cc"};

}  // namespace

void add_geometry(Schema& s) {
  s.add_choice("geometry.vessel", "none", {"none", "strea1", "lab_cc", "stl"},
               "Vessel walls: none (only dem.floor), strea1 / lab_cc (the coaters of "
               "docs/cases.md, z = 0 at the distributor top), stl (a triangle mesh)");
  for (const char* c : kCases) {
    const bool strea1 = std::string(c) == "strea1";
    const std::string pre = std::string("geometry.") + c + ".";
    const config::When when{"geometry.vessel", c};
    for (const auto& d : kDimensions) {
      auto& k = s.add_double(pre + d.key, strea1 ? d.strea1 : d.lab_cc, "m", d.doc, 0.0);
      k.min_exclusive = d.positive;
      k.when = when;
    }
    s.add_choice(pre + "distributor", strea1 ? "bowl" : "flat", {"bowl", "flat"},
                 "Distributor: bowl (flat base D_i..D_b, sloped ring up to D_c at H_d) or flat "
                 "(plate of diameter D_c at z = 0)")
        .when = when;
    s.add_double(pre + "tube_wall", 1e-3, "m",
                 "Wurster tube wall thickness (not in the source: 1 mm assumed)", 0.0)
        .when = when;
    s.add_bool(pre + "closed_top", true,
               "Close the top of the expansion chamber with a wall (the outlet filter keeps the "
               "pellets in; for the gas it is the outlet)")
        .when = when;
  }
  // The spray cone (docs/models/spray-cone.md), for every vessel kind: the pellets the
  // drying node wets and the spray zone of the analysis regions.
  s.add_vec3("geometry.spray_cone.nozzle", {0.0, 0.0, 0.0}, "m",
             "Nozzle position, the apex of the spray cone (centre of the distributor)");
  s.add_vec3("geometry.spray_cone.axis", {0.0, 0.0, 1.0}, "",
             "Spray direction (normalised on use; must not be zero)");
  s.add_double("geometry.spray_cone.height", 0.045, "m",
               "L: height of the solid spray cone along its axis (docs/cases.md, Geometry)", 0.0)
      .min_exclusive = true;
  s.add_double("geometry.spray_cone.half_angle", 30.0, "deg",
               "theta: half-angle of the spray cone (docs/cases.md, Geometry)", 0.0, 80.0)
      .min_exclusive = true;
  s.add_string("geometry.stl.file", "",
               "STL file (binary or ASCII) of the vessel walls; relative to the working directory")
      .when = config::When{"geometry.vessel", "stl"};
  s.add_double("geometry.stl.scale", 1.0, "",
               "Factor from the file's units to m (0.001 for a mesh in mm)", 0.0)
      .when = config::When{"geometry.vessel", "stl"};
}

namespace {

[[noreturn]] void fail(const std::string& msg) { throw config::ConfigError(msg); }

std::string metres(double v) {
  std::ostringstream os;
  os << v << " m";
  return os.str();
}

}  // namespace

// The same checks as wurster::geometry::validate, phrased with the config keys (this
// library does not link the geometry kernel).
void check_geometry(const config::Config& cfg) {
  const auto axis = cfg.get_vec3("geometry.spray_cone.axis");
  if (!(std::hypot(axis[0], axis[1], axis[2]) > 0.0)) {
    fail("geometry.spray_cone.axis: must not be the zero vector");
  }
  const std::string& vessel = cfg.get_string("geometry.vessel");
  if (vessel == "stl") {
    if (cfg.get_string("geometry.stl.file").empty()) {
      fail("geometry.stl.file: must name an STL file when geometry.vessel is 'stl'");
    }
    return;
  }
  if (vessel != "strea1" && vessel != "lab_cc") return;
  const std::string pre = "geometry." + vessel + ".";
  auto get = [&](const char* k) { return cfg.get_double(pre + k); };
  const double d_t = get("d_t"), d_c = get("d_c"), d_b = get("d_b"), d_i = get("d_i");
  const double d_n = get("d_n"), h_0 = get("h_0"), h_d = get("h_d"), h_p = get("h_p");
  const double h_t = get("h_t"), wall = get("tube_wall"), d_e = get("d_e");
  const double top = h_0 + get("h_c") + get("h_e");
  if (!(wall > 0.0 && wall < 0.5 * d_t)) {
    fail(pre + "tube_wall: " + metres(wall) +
         " must be > 0 and thinner than d_t/2 = " + metres(0.5 * d_t));
  }
  if (d_n > d_i)
    fail(pre + "d_n: nozzle " + metres(d_n) + " must fit in the central hole d_i = " + metres(d_i));
  const bool bowl = cfg.get_string(pre + "distributor") == "bowl";
  if (bowl) {
    if (!(d_b > d_i))
      fail(pre + "d_b: " + metres(d_b) + " must exceed d_i = " + metres(d_i) +
           " (bowl distributor)");
    if (!(d_b < d_c))
      fail(pre + "d_b: " + metres(d_b) + " must be less than d_c = " + metres(d_c) +
           " (bowl distributor)");
    if (!(h_d > 0.0 && h_d <= h_0)) {
      fail(pre + "h_d: bowl height " + metres(h_d) + " must be > 0 and not exceed h_0 = " +
           metres(h_0) + " (both from the base; the cone starts at h_0)");
    }
  } else if (!(d_i < d_c)) {
    fail(pre + "d_i: " + metres(d_i) + " must be less than d_c = " + metres(d_c));
  }
  if (!(h_p + h_t < top)) {
    fail(pre + "h_t: tube top h_p + h_t = " + metres(h_p + h_t) +
         " must be below the vessel top h_0 + h_c + h_e = " + metres(top));
  }
  // The tube must stand free of the wall: the narrowest place it spans is its lower edge
  // (the wall widens upwards from the base) unless the cone narrows.
  const double r_low =
      bowl ? (h_p >= h_d ? 0.5 * d_c : 0.5 * (d_b + (d_c - d_b) * h_p / h_d)) : 0.5 * d_c;
  if (!(0.5 * d_t < r_low) || !(d_t < d_e)) {
    fail(pre + "d_t: tube diameter " + metres(d_t) +
         " does not fit in the vessel at its lower edge (wall diameter " + metres(2.0 * r_low) +
         ")");
  }
}

}  // namespace wurster::runconfig::sections
