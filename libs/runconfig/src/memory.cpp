// What a run needs in memory, from its particle and cell counts (`wurster check` shows it;
// the launcher refuses a run that cannot fit in this machine's memory).
//
// The bytes per cell and per particle are measured, not derived (peak resident memory,
// /usr/bin/time -f %M, of the standalone nodes at two sizes, the slope between them):
//  - cfd-node --standalone, fv backend, 16x16x64 and 32x32x128 cells: 32.0 and 116.1 MB,
//    0.73 kB per cell (velocity, pressure, scalars, the solver's vectors and multigrid
//    levels, the output buffers);
//  - dem-node --standalone, settle-box lattice of 4,000 and 16,000 pellets: 24.5 and
//    30.5 MB, 0.5 kB per particle (before contacts form).
// On top: the coupler's copies of the exchanged arrays and the contact springs of a dense
// bed (about 6 contacts per pellet), not measured here; so the estimate rounds up to
// 1 kB per cell and 1 kB per particle, plus 20 MB per process (the baseline above).
#include <unistd.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "sections.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::runconfig {

namespace {

constexpr double kBytesPerCell = 1000.0;
constexpr double kBytesPerParticle = 1000.0;
constexpr double kBytesPerProcess = 20e6;

double smallest_diameter(const config::Config& cfg) {
  const std::string size = cfg.get_string("dem.insertion.size.model");
  if (size == "mixture" || size == "table") {
    double d = INFINITY;
    for (const double x : sections::number_list(cfg, "dem.insertion.size." + size + ".diameters")) {
      d = std::min(d, x);
    }
    return d;
  }
  if (size == "normal" || size == "lognormal") {
    return cfg.get_double("dem.insertion.size." + size + ".min");
  }
  return cfg.get_double("dem.particle.diameter");
}

std::string gigabytes(double bytes) {
  std::ostringstream os;
  os.precision(bytes < 1e9 ? 2 : 3);
  os << bytes / 1e9 << " GB";
  return os.str();
}

}  // namespace

MemoryEstimate estimate_memory(const config::Config& cfg) {
  MemoryEstimate e;
  const auto cells = cfg.get_int3("grid.cells");
  e.cells =
      static_cast<double>(cells[0]) * static_cast<double>(cells[1]) * static_cast<double>(cells[2]);
  const std::string model = cfg.get_string("dem.insertion.model");
  if (model == "lattice") {
    const auto n = cfg.get_int3("dem.insertion.lattice.count");
    e.particles = static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]);
    e.particles_from = "dem.insertion.lattice.count";
  } else if (model == "fill" && cfg.get_string("dem.insertion.fill.target") == "count") {
    e.particles = static_cast<double>(cfg.get_int("dem.insertion.fill.count"));
    e.particles_from = "dem.insertion.fill.count";
  } else if (model == "fill") {
    // At most this many: every pellet of the smallest diameter.
    const double d = smallest_diameter(cfg);
    const double m = cfg.get_double("dem.particle.density") * std::numbers::pi / 6.0 * d * d * d;
    e.particles = std::ceil(cfg.get_double("dem.insertion.fill.mass") / m);
    e.particles_from = "dem.insertion.fill.mass over the smallest pellet's mass (at most)";
  } else {
    e.particles_from = "dem.insertion.bed_file.path (counted when dem-node reads it)";
  }
  const double processes = cfg.get_bool("drying.enabled") ? 4.0 : 3.0;
  e.bytes =
      processes * kBytesPerProcess + e.cells * kBytesPerCell + e.particles * kBytesPerParticle;
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  e.machine_bytes =
      pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
  return e;
}

std::string MemoryEstimate::text() const {
  std::ostringstream os;
  os.precision(6);
  os << "memory estimate: " << particles << " particles (" << particles_from << "), " << cells
     << " cells (grid.cells): about " << gigabytes(bytes);
  if (machine_bytes > 0) os << " of the " << gigabytes(machine_bytes) << " of this machine";
  return os.str();
}

void check_memory(const config::Config& cfg) {
  const MemoryEstimate e = estimate_memory(cfg);
  if (e.machine_bytes > 0 && e.bytes > e.machine_bytes) {
    std::ostringstream os;
    os.precision(6);
    os << "grid.cells / " << e.particles_from << ": " << e.cells << " cells and " << e.particles
       << " particles need about " << gigabytes(e.bytes) << " (about 1 kB each, "
       << "libs/runconfig/src/memory.cpp), more than the " << gigabytes(e.machine_bytes)
       << " of memory of this machine";
    throw config::ConfigError(os.str());
  }
}

}  // namespace wurster::runconfig
