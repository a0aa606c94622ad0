#include "wurster/coupler/exchange.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "particle_centre.hpp"
#include "wurster/coupler/block_team.hpp"

namespace wurster::coupler {

using detail::centre;

namespace {

// The particle volume (and with kDrag the drag terms sum(K_p)/V and sum(K_p v_p)/V) of every
// cell, in particle order, as `cell += share`; while consecutive entries hit the same cell
// (the particles come sorted by position) its sums stay in registers: the same additions in
// the same order, without a store and reload between them. The drag sums are those of
// add_drag_to_cells, added in the same order, so one pass gives what the two did.
template <bool kDrag>
void sum_into_cells(const ParticleView& p, const ParticleWeights& w, std::span<const double> k_p,
                    double vc, CellFields& out) {
  std::size_t run = SIZE_MAX;
  double sum = 0.0, a = 0.0, e0 = 0.0, e1 = 0.0, e2 = 0.0;
  auto store = [&] {
    if (run == SIZE_MAX) return;
    out.gas_fraction[run] = sum;
    if constexpr (kDrag) {
      out.drag_implicit[run] = a;
      out.drag_explicit[3 * run] = e0;
      out.drag_explicit[3 * run + 1] = e1;
      out.drag_explicit[3 * run + 2] = e2;
    }
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = p.diameter[i];
    const double vp = std::numbers::pi * d * d * d / 6.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      if (c != run) {
        store();
        run = c;
        sum = out.gas_fraction[c];
        if constexpr (kDrag) {
          a = out.drag_implicit[c];
          e0 = out.drag_explicit[3 * c];
          e1 = out.drag_explicit[3 * c + 1];
          e2 = out.drag_explicit[3 * c + 2];
        }
      }
      sum += w.weight[k] * vp;
      if constexpr (kDrag) {
        const double share = w.weight[k] * k_p[i] / vc;
        a += share;
        e0 += share * p.velocity[3 * i];
        e1 += share * p.velocity[3 * i + 1];
        e2 += share * p.velocity[3 * i + 2];
      }
    }
  }
  store();
}

}  // namespace

void map_gas_fraction(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                      double min_gas_fraction, CellFields& out, std::span<const double> k_p) {
  const std::size_t nc = grid.size();
  out.gas_fraction.assign(nc, 0.0);
  out.drag_implicit.assign(nc, 0.0);
  out.drag_explicit.assign(3 * nc, 0.0);
  out.clamped_cells = 0;
  if (k_p.empty()) {
    sum_into_cells<false>(p, w, k_p, grid.cell_volume(), out);
  } else {
    if (k_p.size() != p.size()) {
      throw std::invalid_argument("map_gas_fraction: " + std::to_string(k_p.size()) +
                                  " drag coefficients for " + std::to_string(p.size()) +
                                  " particles");
    }
    sum_into_cells<true>(p, w, k_p, grid.cell_volume(), out);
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

namespace {

// The implicit and explicit drag terms of the cells, sum(K_p)/V and sum(K_p v_p)/V, in
// particle order (serial: the sums are bitwise the same however K_p was computed). As in
// map_gas_fraction, a run of entries in one cell is summed in registers (the same additions
// in the same order).
void add_drag_to_cells(const ParticleView& p, const ParticleWeights& w, std::span<const double> k_p,
                       double vc, CellFields& cells) {
  std::size_t run = SIZE_MAX;
  double a = 0.0, e0 = 0.0, e1 = 0.0, e2 = 0.0;
  auto store = [&] {
    if (run == SIZE_MAX) return;
    cells.drag_implicit[run] = a;
    cells.drag_explicit[3 * run] = e0;
    cells.drag_explicit[3 * run + 1] = e1;
    cells.drag_explicit[3 * run + 2] = e2;
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double kp = k_p[i];
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      const std::size_t c = w.cell[k];
      if (c != run) {
        store();
        run = c;
        a = cells.drag_implicit[c];
        e0 = cells.drag_explicit[3 * c];
        e1 = cells.drag_explicit[3 * c + 1];
        e2 = cells.drag_explicit[3 * c + 2];
      }
      const double share = w.weight[k] * kp / vc;
      a += share;
      e0 += share * p.velocity[3 * i];
      e1 += share * p.velocity[3 * i + 1];
      e2 += share * p.velocity[3 * i + 2];
    }
  }
  store();
}

}  // namespace

namespace {

// Particles per drag-law batch in compute_forces (one virtual call and one validation pass
// each; the block's inputs stay in L1).
constexpr std::int64_t kForceBlock = 64;

// The gas the trilinear interpolation reads, interleaved per cell (u, grad p, and T and a
// pad if there is a temperature): each stencil corner is one gather of adjacent values,
// and the sums run side by side (the same sums as interpolate()'s, so bitwise the same).
std::vector<double> packed_gas(const CouplingGrid& ig, const GasView& igas, bool has_t) {
  const std::size_t stride = has_t ? 8 : 6;
  std::vector<double> packed(stride * ig.size(), 0.0);
  for (std::size_t c = 0; c < ig.size(); ++c) {
    for (std::size_t j = 0; j < 3; ++j) {
      packed[stride * c + j] = igas.velocity[3 * c + j];
      packed[stride * c + 3 + j] = igas.pressure_gradient[3 * c + j];
    }
    if (has_t) packed[stride * c + 6] = igas.temperature[c];
  }
  return packed;
}

}  // namespace

namespace {

// What every block of compute_forces reads: its arguments, resolved once.
struct ForceContext {
  const ForceExchange& args;
  const CouplingGrid& ig;  // the grid and gas the trilinear interpolation runs on
  const GasView& igas;
  bool has_t;
  const double* packed;  // packed_gas() (null with interpolation by the weights)
};

// A block's drag-law inputs and results, and the slip and pressure gradient they need.
struct ForceScratch {
  std::array<drag::DragInput, kForceBlock> in;
  std::array<drag::DragResult, kForceBlock> out;
  std::array<Eigen::Vector3d, kForceBlock> slip, grad_p;
};

// Particles [first, first + m) of compute_forces (m <= kForceBlock): interpolation, the drag
// law on the whole block, forces. Each writes only its own entries. Returns false, with
// the message naming the first refused particle of the block, if the drag law refuses one
// of its inputs (the block's outputs are then not written).
bool force_block(const ForceContext& c, ForceScratch& s, std::size_t first, std::size_t m,
                 std::string& failure) {
  const ForceExchange& a = c.args;
  const ParticleView& p = a.particles;
  const ParticleWeights& w = a.weights;
  const GasView& gas = a.gas;
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t i = first + j;
    const Eigen::Vector3d x = centre(p, i);
    const Eigen::Vector3d v(p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]);
    double g[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // u, grad p, T, pad
    if (a.interpolate_with_weights) {
      for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
        for (std::size_t d = 0; d < 3; ++d) {
          g[d] += w.weight[k] * gas.velocity[3 * w.cell[k] + d];
          g[3 + d] += w.weight[k] * gas.pressure_gradient[3 * w.cell[k] + d];
        }
      }
      if (c.has_t) c.ig.interpolate(c.igas.temperature, 1, x, {&g[6], 1});
    } else if (c.has_t) {
      c.ig.interpolate_pairs<4>(x, c.packed, g);
    } else {
      c.ig.interpolate_pairs<3>(x, c.packed, g);
    }
    double eps = 0.0;
    for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
      eps += w.weight[k] * a.cells.gas_fraction[w.cell[k]];
    }
    s.slip[j] = Eigen::Vector3d(g[0], g[1], g[2]) - v;
    s.grad_p[j] = Eigen::Vector3d(g[3], g[4], g[5]);
    drag::DragInput& d = s.in[j];
    d.gas_fraction = std::min(eps, 1.0);  // round-off of a weighted mean of values <= 1
    d.slip_speed = s.slip[j].norm();
    d.diameter = p.diameter[i];
    d.gas_density = gas.density;
    d.gas_viscosity = gas.viscosity;
    if (c.has_t) a.gas_temperature[i] = g[6];
  }
  try {
    a.law.evaluate_batch({s.in.data(), m}, {s.out.data(), m});
  } catch (const std::exception& e) {
    // The first refused particle of the block, named (evaluate throws the same message).
    std::size_t j = 0;
    std::string what = e.what();
    for (; j < m; ++j) {
      try {
        (void)a.law.evaluate(s.in[j]);
      } catch (const std::exception& ej) {
        what = ej.what();
        break;
      }
    }
    failure = "drag law '" + std::string(a.law.name()) + "' at particle " +
              std::to_string(p.id[first + std::min(j, m - 1)]) + ": " + what;
    return false;
  }
  double d_last = -1.0, vp = 0.0;  // V_p of the last diameter (beds are monodisperse)
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t i = first + j;
    const double d = p.diameter[i];
    if (d != d_last) {
      vp = std::numbers::pi * d * d * d / 6.0;
      d_last = d;
    }
    const double kp = s.out[j].k_p;
    const Eigen::Vector3d f = kp * s.slip[j] - vp * s.grad_p[j];
    for (int k = 0; k < 3; ++k) {
      a.force[3 * i + k] = f[k];
      if (!a.drag_force.empty()) {
        a.drag_force[3 * i + k] = kp * s.slip[j][k];
      }
    }
    a.k_p[i] = kp;
    a.reynolds[i] = s.in[j].gas_fraction * gas.density * d * s.in[j].slip_speed / gas.viscosity;
  }
  return true;
}

// Force blocks per claim of the block team (256 particles: the claims' cost stays small).
constexpr std::int64_t kBlocksPerClaim = 4;

}  // namespace

void compute_forces(const ForceExchange& args) {
  const CouplingGrid& ig = args.interp_grid != nullptr ? *args.interp_grid : args.grid;
  const GasView& igas = args.interp_gas != nullptr ? *args.interp_gas : args.gas;
  const bool has_t = !igas.temperature.empty();
  const std::vector<double> packed =
      args.interpolate_with_weights ? std::vector<double>{} : packed_gas(ig, igas, has_t);
  const ForceContext ctx{args, ig, igas, has_t, packed.data()};
  // Pass 1, per block of particles on the block team (each block writes only its own
  // entries): interpolation, the drag law on the whole block, forces. Pass 2, serial in
  // particle order: the cell sums, so that they and every result are bitwise the same for
  // any thread count. An input the drag law refuses is reported for the lowest such block,
  // after the blocks (a block may not throw).
  const auto n = static_cast<std::int64_t>(args.particles.size());
  const std::int64_t blocks = (n + kForceBlock - 1) / kForceBlock;
  std::int64_t failed_block = blocks;
  std::string failure;
  std::mutex failure_mutex;
  BlockTeam::shared().run(
      (blocks + kBlocksPerClaim - 1) / kBlocksPerClaim, BlockTeam::threads(), [&](std::int64_t c) {
        ForceScratch s;
        const std::int64_t end = std::min(blocks, (c + 1) * kBlocksPerClaim);
        for (std::int64_t b = c * kBlocksPerClaim; b < end; ++b) {
          const std::int64_t first = b * kForceBlock;
          std::string what;
          if (!force_block(ctx, s, static_cast<std::size_t>(first),
                           static_cast<std::size_t>(std::min(kForceBlock, n - first)), what)) {
            const std::lock_guard<std::mutex> lock(failure_mutex);
            if (b < failed_block) {
              failed_block = b;
              failure = std::move(what);
            }
          }
        }
      });
  if (failed_block < blocks) {
    throw std::invalid_argument(failure);
  }
  if (args.cell_terms) {
    add_drag_to_cells(args.particles, args.weights, args.k_p, args.grid.cell_volume(), args.cells);
  }
}

void add_cell_terms(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                    std::span<const double> k_p, const GasView& gas, CellFields& cells,
                    bool interpolate_with_weights, std::span<double> drag_force,
                    const CouplingGrid* interp_grid, const GasView* interp_gas) {
  add_drag_to_cells(p, w, k_p, grid.cell_volume(), cells);
  drag_at_particles(grid, p, w, k_p, gas, interpolate_with_weights, drag_force, interp_grid,
                    interp_gas);
}

void drag_at_particles(const CouplingGrid& grid, const ParticleView& p, const ParticleWeights& w,
                       std::span<const double> k_p, const GasView& gas,
                       bool interpolate_with_weights, std::span<double> drag_force,
                       const CouplingGrid* interp_grid, const GasView* interp_gas) {
  const CouplingGrid& ig = interp_grid != nullptr ? *interp_grid : grid;
  const GasView& igas = interp_gas != nullptr ? *interp_gas : gas;
  if (drag_force.empty()) {
    return;
  }
  // Per particle, in blocks on the block team (each writes only its own entries).
  constexpr std::size_t kBlock = 1024;
  const std::size_t n = p.size();
  BlockTeam::shared().run(
      static_cast<std::int64_t>((n + kBlock - 1) / kBlock), BlockTeam::threads(),
      [&](std::int64_t b) {
        const std::size_t end = std::min(n, (static_cast<std::size_t>(b) + 1) * kBlock);
        for (std::size_t i = static_cast<std::size_t>(b) * kBlock; i < end; ++i) {
          const double v[3] = {p.velocity[3 * i], p.velocity[3 * i + 1], p.velocity[3 * i + 2]};
          double u[3] = {0, 0, 0};
          if (interpolate_with_weights) {
            for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) {
              for (int j = 0; j < 3; ++j) {
                u[j] += w.weight[k] * gas.velocity[3 * w.cell[k] + j];
              }
            }
          } else {
            ig.interpolate(igas.velocity, 3, centre(p, i), u);
          }
          for (int j = 0; j < 3; ++j) {
            drag_force[3 * i + j] = k_p[i] * (u[j] - v[j]);
          }
        }
      });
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
                                  std::to_string(size) + " values, expected " + std::to_string(n) +
                                  " (one per particle)");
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
