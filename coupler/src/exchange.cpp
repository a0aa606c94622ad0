#include "wurster/coupler/exchange.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace wurster::coupler {

namespace {

Eigen::Vector3d centre(const ParticleView& p, std::size_t i) {
  return {p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]};
}

[[noreturn]] void outside(const CouplingGrid& grid, const ParticleView& p, std::size_t i) {
  const Eigen::Vector3d x = centre(p, i);
  std::ostringstream os;
  os << "particle " << p.id[i] << " at (" << x.x() << ", " << x.y() << ", " << x.z()
     << ") m left the coupling grid [" << grid.lower().transpose() << "] - ["
     << grid.upper().transpose() << "] m; enlarge grid.lower/grid.upper or add walls";
  throw std::runtime_error(os.str());
}

// Clamps a point into the grid box (satellite points of a particle near the boundary).
Eigen::Vector3d into_grid(const CouplingGrid& grid, Eigen::Vector3d x) {
  for (int d = 0; d < 3; ++d) {
    x[d] = std::clamp(x[d], grid.lower()[d], grid.upper()[d]);
  }
  return x;
}

}  // namespace

MappingOptions::Kind mapping_kind(const std::string& name) {
  if (name == "pcm") {
    return MappingOptions::Kind::kPcm;
  }
  if (name == "divided") {
    return MappingOptions::Kind::kDivided;
  }
  if (name == "gaussian") {
    return MappingOptions::Kind::kGaussian;
  }
  throw std::invalid_argument("unknown mapping '" + name + "'; valid: pcm, divided, gaussian");
}

ParticleWeights map_particles(const CouplingGrid& grid, const ParticleView& p,
                              const MappingOptions& options) {
  ParticleWeights w;
  const std::size_t n = p.size();
  w.offset.reserve(n + 1);
  w.offset.push_back(0);
  w.cell.reserve(n);
  w.weight.reserve(n);
  std::vector<std::pair<std::size_t, double>> scratch;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x = centre(p, i);
    const auto home = grid.cell_of(x);
    if (!home) {
      outside(grid, p, i);
    }
    scratch.clear();
    switch (options.kind) {
      case MappingOptions::Kind::kPcm:
        scratch.emplace_back(*home, 1.0);
        break;
      case MappingOptions::Kind::kDivided: {
        // Sub-cube centres inside the sphere, equal weights; points past the grid faces
        // are held at the face (their volume stays in the boundary cell).
        const int k = options.divided_k;
        const double r = 0.5 * p.diameter[i];
        const double h = 2.0 * r / k;
        for (int a = 0; a < k; ++a) {
          for (int b = 0; b < k; ++b) {
            for (int c = 0; c < k; ++c) {
              const Eigen::Vector3d off(-r + (a + 0.5) * h, -r + (b + 0.5) * h,
                                        -r + (c + 0.5) * h);
              if (off.squaredNorm() <= r * r) {
                scratch.emplace_back(*grid.cell_of(into_grid(grid, x + off)), 1.0);
              }
            }
          }
        }
        break;
      }
      case MappingOptions::Kind::kGaussian: {
        const double s = options.sigma;
        const auto& hcell = grid.spacing();
        const auto& nc = grid.cells();
        std::size_t lo[3], hi[3];
        for (int d = 0; d < 3; ++d) {
          const double a = (x[d] - 3 * s - grid.lower()[d]) / hcell[d];
          const double b = (x[d] + 3 * s - grid.lower()[d]) / hcell[d];
          lo[d] = static_cast<std::size_t>(std::clamp(std::floor(a), 0.0, double(nc[d] - 1)));
          hi[d] = static_cast<std::size_t>(std::clamp(std::floor(b), 0.0, double(nc[d] - 1)));
        }
        for (std::size_t kz = lo[2]; kz <= hi[2]; ++kz) {
          for (std::size_t ky = lo[1]; ky <= hi[1]; ++ky) {
            for (std::size_t kx = lo[0]; kx <= hi[0]; ++kx) {
              const Eigen::Vector3d c(grid.lower()[0] + (double(kx) + 0.5) * hcell[0],
                                      grid.lower()[1] + (double(ky) + 0.5) * hcell[1],
                                      grid.lower()[2] + (double(kz) + 0.5) * hcell[2]);
              const double q = (c - x).squaredNorm() / (2 * s * s);
              if (q <= 4.5) {  // within 3 sigma
                scratch.emplace_back(kx + nc[0] * (ky + nc[1] * kz), std::exp(-q));
              }
            }
          }
        }
        if (scratch.empty()) {
          scratch.emplace_back(*home, 1.0);  // kernel narrower than a cell: all in the home cell
        }
        break;
      }
    }
    double total = 0;
    for (const auto& e : scratch) {
      total += e.second;
    }
    // Merge repeated cells so each particle lists a cell once.
    std::sort(scratch.begin(), scratch.end());
    for (std::size_t k = 0; k < scratch.size();) {
      const std::size_t cell = scratch[k].first;
      double sum = 0;
      for (; k < scratch.size() && scratch[k].first == cell; ++k) {
        sum += scratch[k].second;
      }
      w.cell.push_back(cell);
      w.weight.push_back(sum / total);
    }
    w.offset.push_back(w.cell.size());
  }
  return w;
}

void map_gas_fraction(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                      double min_gas_fraction, CellFields& out) {
  const std::size_t nc = grid.size();
  out.gas_fraction.assign(nc, 0.0);
  out.drag_implicit.assign(nc, 0.0);
  out.drag_explicit.assign(3 * nc, 0.0);
  out.clamped_cells = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = p.diameter[i];
    const double vp = std::numbers::pi * d * d * d / 6.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      out.gas_fraction[w.cell[k]] += w.weight[k] * vp;
    }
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
         << "fraction " << eps << "); use larger coupling cells (grid.cells), a smoothing "
         << "mapping, or set coupling.min_gas_fraction";
      throw std::runtime_error(os.str());
    } else {
      out.gas_fraction[c] = eps;
    }
  }
}

void compute_forces(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                    const GasView& gas, const drag::DragLaw& law, CellFields& cells,
                    std::span<double> force, std::span<double> k_p, std::span<double> reynolds,
                    std::span<double> gas_temperature, bool interpolate_with_weights,
                    std::span<double> drag_force) {
  const double vc = grid.cell_volume();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d x = centre(p, i);
    const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    double u[3] = {0, 0, 0}, gp[3] = {0, 0, 0};
    if (interpolate_with_weights) {
      for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
        for (int j = 0; j < 3; ++j) {
          u[j] += w.weight[k] * gas.velocity[3 * w.cell[k] + j];
          gp[j] += w.weight[k] * gas.pressure_gradient[3 * w.cell[k] + j];
        }
      }
    } else {
      grid.interpolate(gas.velocity, 3, x, u);
      grid.interpolate(gas.pressure_gradient, 3, x, gp);
    }
    double eps = 0.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      eps += w.weight[k] * cells.gas_fraction[w.cell[k]];
    }
    const Eigen::Vector3d slip = Eigen::Vector3d(u[0], u[1], u[2]) - v;
    const double d = p.diameter[i];
    const double vp = std::numbers::pi * d * d * d / 6.0;
    drag::DragInput in;
    in.gas_fraction = std::min(eps, 1.0);  // round-off of a weighted mean of values <= 1
    in.slip_speed = slip.norm();
    in.diameter = d;
    in.gas_density = gas.density;
    in.gas_viscosity = gas.viscosity;
    const double kp = law.evaluate(in).k_p;
    const Eigen::Vector3d f = kp * slip - vp * Eigen::Vector3d(gp[0], gp[1], gp[2]);
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      const double share = w.weight[k] * kp / vc;
      cells.drag_implicit[c] += share;
      for (int j = 0; j < 3; ++j) {
        cells.drag_explicit[3 * c + j] += share * v[j];
      }
    }
    for (int j = 0; j < 3; ++j) {
      force[3 * i + j] = f[j];
      if (!drag_force.empty()) {
        drag_force[3 * i + j] = kp * slip[j];
      }
    }
    k_p[i] = kp;
    reynolds[i] = in.gas_fraction * gas.density * d * in.slip_speed / gas.viscosity;
    if (!gas.temperature.empty()) {
      double t = 0;
      grid.interpolate(gas.temperature, 1, x, {&t, 1});
      gas_temperature[i] = t;
    }
  }
}

MomentumExchange momentum_exchange(const CouplingGrid& grid, const GasView& gas,
                                   const CellFields& cells, std::span<const double> drag_force) {
  MomentumExchange m;
  for (std::size_t i = 0; i < drag_force.size() / 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      m.on_particles[j] += drag_force[3 * i + j];
    }
  }
  const double vc = grid.cell_volume();
  for (std::size_t c = 0; c < grid.size(); ++c) {
    for (int j = 0; j < 3; ++j) {
      m.from_gas[j] +=
          vc * (cells.drag_implicit[c] * gas.velocity[3 * c + j] - cells.drag_explicit[3 * c + j]);
    }
  }
  return m;
}

void map_heat_exchange(const CouplingGrid& grid, const ParticleWeights& w,
                       const ParticleTransfer& t, HeatCellFields& out) {
  const std::size_t n = w.offset.empty() ? 0 : w.offset.size() - 1;
  auto need = [n](std::size_t size, const char* name, bool optional) {
    if (size != n && !(optional && size == 0)) {
      throw std::invalid_argument(std::string("heat exchange: ") + name + " has " +
                                  std::to_string(size) + " values, expected " +
                                  std::to_string(n) + " (one per particle)");
    }
  };
  need(t.heat_conductance.size(), "heat_conductance", false);
  need(t.surface_temperature.size(), "surface_temperature", false);
  need(t.mass_conductance.size(), "mass_conductance", false);
  need(t.surface_vapour_fraction.size(), "surface_vapour_fraction", false);
  need(t.vapour_enthalpy.size(), "vapour_enthalpy", true);
  const std::size_t nc = grid.size();
  for (auto* v : {&out.heat_implicit, &out.heat_explicit, &out.vapour_implicit,
                  &out.vapour_explicit, &out.enthalpy_implicit, &out.enthalpy_explicit}) {
    v->assign(nc, 0.0);
  }
  const double inv_v = 1.0 / grid.cell_volume();
  for (std::size_t i = 0; i < n; ++i) {
    const double ha = t.heat_conductance[i];
    const double g = t.mass_conductance[i];
    if (!(ha >= 0.0) || !(g >= 0.0)) {
      throw std::invalid_argument("heat exchange: particle index " + std::to_string(i) +
                                  " has a negative or NaN conductance (hA " + std::to_string(ha) +
                                  " W/K, G " + std::to_string(g) + " kg/s)");
    }
    const double ts = t.surface_temperature[i];
    const double ys = t.surface_vapour_fraction[i];
    const double e = t.vapour_enthalpy.empty() ? 0.0 : t.vapour_enthalpy[i];
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      const double wh = w.weight[k] * ha * inv_v;
      const double wg = w.weight[k] * g * inv_v;
      out.heat_implicit[c] += wh;
      out.heat_explicit[c] += wh * ts;
      out.vapour_implicit[c] += wg;
      out.vapour_explicit[c] += wg * ys;
      out.enthalpy_implicit[c] += wg * e;
      out.enthalpy_explicit[c] += wg * ys * e;
    }
  }
}

void distribute_heat_exchange(const ParticleWeights& w, const ParticleTransfer& t,
                              std::span<const double> exchange_temperature,
                              std::span<const double> exchange_vapour_fraction,
                              std::span<double> heat, std::span<double> vapour) {
  const std::size_t n = w.offset.empty() ? 0 : w.offset.size() - 1;
  if (heat.size() != n || vapour.size() != n) {
    throw std::invalid_argument("heat exchange: output arrays differ from the particle count");
  }
  for (std::size_t i = 0; i < n; ++i) {
    double q = 0.0, m = 0.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      if (c >= exchange_temperature.size() || c >= exchange_vapour_fraction.size()) {
        throw std::invalid_argument("heat exchange: cfd-node returned no exchange means for cell " +
                                    std::to_string(c));
      }
      q += w.weight[k] * (t.surface_temperature[i] - exchange_temperature[c]);
      m += w.weight[k] * (t.surface_vapour_fraction[i] - exchange_vapour_fraction[c]);
    }
    heat[i] = t.heat_conductance[i] * q;
    vapour[i] = t.mass_conductance[i] * m;
  }
}

}  // namespace wurster::coupler
