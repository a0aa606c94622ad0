// The physical range of every key with a unit: what `wurster check` lets through.
//
// The sections give each key the bounds that follow from its meaning (> 0, a fraction in
// [0, 1]); here every key with a unit gets the bounds that keep it physical, with the
// reason, so that an infinite flow rate, a 1e308 m diameter or a temperature in degC
// written as K is refused before any process starts. The bounds are wide on purpose: they
// catch unit slips and overflow, not unusual but real apparatus. The reasons are printed
// in `wurster config-reference` and in the error.
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "sections.hpp"

namespace wurster::runconfig::sections {

namespace {

struct Range {
  double lo, hi;
  const char* reason;
};

// Keys whose range depends on what they are, not on their unit alone.
const std::map<std::string, Range>& by_path() {
  static const std::map<std::string, Range> m = [] {
    std::map<std::string, Range> r;
    const Range size{0.0, 0.1,
                     "pellets and granules of a coater are 0.1-5 mm; 0.1 m is a "
                     "stone, and a larger value is a unit slip (mm written as m)"};
    r["dem.particle.diameter"] = size;
    for (const char* model : {"normal", "lognormal"}) {
      for (const char* k : {"mean", "std", "min", "max"}) {
        r[std::string("dem.insertion.size.") + model + "." + k] = size;
      }
    }
    r["dem.particle.density"] = {0.0, 1e10,
                                 "above the densest solid (osmium, 22590 kg/m3) on purpose: "
                                 "pellets of 1e9 kg/m3 stay in place under the gas, which the "
                                 "packed-bed and coarse-coupling verification cases use "
                                 "(tests/integration/configs)"};
    r["run.heartbeat_interval"] = {1e-3, 10.0,
                                   "below 1 ms the heartbeats load the cores; above 10 s a dead "
                                   "process is noticed too late"};
    r["run.heartbeat_timeout"] = {0.01, 600.0,
                                  "at least several heartbeat intervals; above 10 min a hung "
                                  "process holds the run for nothing"};
    r["run.connect_timeout"] = {0.1, 3600.0,
                                "nodes started by hand on other hosts may take a while; an hour "
                                "is the most anyone waits"};
    r["drying.film.pressure"] = {1e3, 1e7,
                                 "from vacuum drying (10 mbar) to 100 bar; the gas is taken as "
                                 "ideal"};
    r["geometry.spray_cone.half_angle"] = {0.0, 80.0,
                                           "a cone opens forward; near 90 deg it is a plane and "
                                           "its height no longer bounds it"};
    r["drying.film.initial_liquid"] = {0.0, 1.0,
                                       "kg liquid per kg pellet: a film heavier than its pellet "
                                       "would drip off"};
    r["drying.film.initial_coating"] = {0.0, 10.0,
                                        "kg coating per kg pellet: ten times the core is a "
                                        "layered granule, not a coated pellet"};
    return r;
  }();
  return m;
}

// Every other key with a unit: by its unit. `lo` applies where it is above the section's
// own lower bound (a length that is a coordinate may be negative, a radius may not).
const std::map<std::string, Range>& by_unit() {
  static const std::map<std::string, Range> m = {
      {"m",
       {-100.0, 100.0, "no coater is 100 m across; a larger length is a unit slip or an overflow"}},
      {"s", {0.0, 1e6, "11.6 days; a coupled run covers seconds to minutes of simulated time"}},
      {"m/s",
       {-1000.0, 1000.0,
        "the gas is incompressible (Mach << 1): 1000 m/s is about three times the speed of "
        "sound in air"}},
      {"m/s2", {-1000.0, 1000.0, "about 100 g; the earth's is 9.81"}},
      {"K",
       {150.0, 1000.0,
        "gas and pellets of a coater are at 273-400 K; below 150 K is likely degC written "
        "as K, above 1000 K no coating survives"}},
      {"kg/m3", {0.0, 25000.0, "osmium, the densest element, is 22590 kg/m3"}},
      {"kg/kg", {0.0, 1.0, "a mass fraction"}},
      {"Pa",
       {0.0, 1.2e12, "diamond, the stiffest solid, has a Young's modulus of about 1.1e12 Pa"}},
      {"Pa s",
       {0.0, 1.0, "air is 1.8e-5 Pa s and water 1e-3; 1 Pa s is a syrup, not a fluidizing gas"}},
      {"W/(m K)", {0.0, 1000.0, "copper conducts 400 W/(m K); a gas conducts about 0.03"}},
      {"J/(kg K)",
       {0.0, 20000.0, "hydrogen, the highest of common substances, has 14300 J/(kg K)"}},
      {"m2/s", {0.0, 1e-2, "gas diffusivities are about 2e-5 m2/s; 1e-2 is 500 times that"}},
      {"m3/h",
       {0.0, 1e5,
        "production fluid-bed coaters take thousands of m3/h; 1e5 is beyond any of them"}},
      {"g/min",
       {0.0, 1e5, "production spray rates are up to a few kg/min; 1e5 g/min is 100 kg/min"}},
      {"kg",
       {0.0, 1e4,
        "a production batch is at most a few hundred kg; the particle count's memory bound "
        "(wurster check) is the tighter limit"}},
      {"N/m",
       {0.0, 1e12, "a contact stiffer than diamond's would need a step far below any DEM step"}},
      {"Hz", {0.0, 1e5, "a DEM step is 1e-6 s or longer: a faster oscillation is not resolved"}},
      {"MB",
       {1.0, 2400.0,
        "a message part (one array) of the protocol's largest state, 1e8 particles x 3 "
        "values x 8 bytes, is 2400 MB"}},
  };
  return m;
}

}  // namespace

void bound_physically(config::KeySpec& k) {
  if (k.unit.empty() || (k.type != config::KeyType::kDouble && k.type != config::KeyType::kVec3 &&
                         k.type != config::KeyType::kInt && k.type != config::KeyType::kInt3)) {
    return;
  }
  const auto& paths = by_path();
  const auto& units = by_unit();
  Range r{};
  if (const auto p = paths.find(k.path); p != paths.end()) {
    r = p->second;
  } else if (const auto u = units.find(k.unit); u != units.end()) {
    r = u->second;
  } else {
    throw std::logic_error("run schema: key '" + k.path + "' has unit '" + k.unit +
                           "', which has no physical range (libs/runconfig/src/ranges.cpp)");
  }
  // The tighter bound wins on each side (a radius keeps its "> 0" against the unit's -100 m;
  // a temperature's ">= 0" gives way to the unit's 150 K).
  if (!k.min || r.lo > *k.min) {
    k.min = r.lo;
    k.min_exclusive = false;
  }
  // A section's own upper bound is kept where it is tighter.
  k.max = k.max ? std::min(*k.max, r.hi) : r.hi;
  if (k.range_reason.empty()) k.range_reason = r.reason;
}

}  // namespace wurster::runconfig::sections
