#include "wurster/coupler/exchange.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace wurster::coupler {

namespace {

std::size_t cell_or_throw(const CouplingGrid& grid, const ParticleView& p, std::size_t i) {
  const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
  const auto c = grid.cell_of(x);
  if (!c) {
    std::ostringstream os;
    os << "particle " << p.id[i] << " at (" << x.x() << ", " << x.y() << ", " << x.z()
       << ") m left the coupling grid [" << grid.lower().transpose() << "] - ["
       << grid.upper().transpose() << "] m; enlarge grid.lower/grid.upper or add walls";
    throw std::runtime_error(os.str());
  }
  return *c;
}

}  // namespace

void map_gas_fraction(const CouplingGrid& grid, const ParticleView& p, double min_gas_fraction,
                      CellFields& out) {
  const std::size_t nc = grid.size();
  out.gas_fraction.assign(nc, 0.0);
  out.drag_implicit.assign(nc, 0.0);
  out.drag_explicit.assign(3 * nc, 0.0);
  out.clamped_cells = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = p.diameter[i];
    out.gas_fraction[cell_or_throw(grid, p, i)] += std::numbers::pi * d * d * d / 6.0;
  }
  const double vc = grid.cell_volume();
  out.min_gas_fraction = 1.0;
  for (std::size_t c = 0; c < nc; ++c) {
    const double eps = 1.0 - out.gas_fraction[c] / vc;
    out.min_gas_fraction = std::min(out.min_gas_fraction, eps);
    if (min_gas_fraction > 0.0 && eps < min_gas_fraction) {
      out.gas_fraction[c] = min_gas_fraction;
      ++out.clamped_cells;
    } else if (eps <= 0.0) {
      std::ostringstream os;
      os << "coupling cell " << c << " holds more particle volume than its own volume (gas "
         << "fraction " << eps << "); use larger coupling cells (grid.cells) or set "
         << "coupling.min_gas_fraction";
      throw std::runtime_error(os.str());
    } else {
      out.gas_fraction[c] = eps;
    }
  }
}

void compute_forces(const CouplingGrid& grid, const ParticleView& p, const GasView& gas,
                    const drag::DragLaw& law, CellFields& cells, std::span<double> force,
                    std::span<double> k_p, std::span<double> reynolds,
                    std::span<double> gas_temperature) {
  const double vc = grid.cell_volume();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
    const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    const std::size_t c = cell_or_throw(grid, p, i);
    double u[3], gp[3];
    grid.interpolate(gas.velocity, 3, x, u);
    grid.interpolate(gas.pressure_gradient, 3, x, gp);
    const Eigen::Vector3d slip = Eigen::Vector3d(u[0], u[1], u[2]) - v;
    const double d = p.diameter[i];
    const double vp = std::numbers::pi * d * d * d / 6.0;
    drag::DragInput in;
    in.gas_fraction = cells.gas_fraction[c];
    in.slip_speed = slip.norm();
    in.diameter = d;
    in.gas_density = gas.density;
    in.gas_viscosity = gas.viscosity;
    const double kp = law.evaluate(in).k_p;
    const Eigen::Vector3d f = kp * slip - vp * Eigen::Vector3d(gp[0], gp[1], gp[2]);
    for (int k = 0; k < 3; ++k) {
      force[3 * i + k] = f[k];
      cells.drag_explicit[3 * c + k] += kp * v[k] / vc;
    }
    cells.drag_implicit[c] += kp / vc;
    k_p[i] = kp;
    reynolds[i] = in.gas_fraction * gas.density * d * in.slip_speed / gas.viscosity;
    if (!gas.temperature.empty()) {
      double t = 0;
      grid.interpolate(gas.temperature, 1, x, {&t, 1});
      gas_temperature[i] = t;
    }
  }
}

}  // namespace wurster::coupler
