#include "wurster/coupler/exchange_step.hpp"

#include <iostream>

#include "wurster/coupler/run_failure.hpp"

namespace wurster::coupler {

void MappingCache::keep(std::uint64_t for_step, ParticleWeights weights, const CellFields& cells) {
  weights_ = std::move(weights);
  cells_.gas_fraction = cells.gas_fraction;
  cells_.clamped_cells = cells.clamped_cells;
  cells_.min_gas_fraction = cells.min_gas_fraction;
  for_step_ = static_cast<std::int64_t>(for_step);
}

std::optional<Mapped> MappingCache::take(std::uint64_t step, std::size_t particles,
                                         std::size_t grid_cells) {
  const bool fits = for_step_ == static_cast<std::int64_t>(step) &&
                    cells_.gas_fraction.size() == grid_cells &&
                    weights_.offset.size() == particles + 1;
  for_step_ = -1;
  if (!fits) return std::nullopt;
  Mapped m;
  m.weights = std::move(weights_);
  m.cells = std::move(cells_);
  m.cells.drag_implicit.assign(grid_cells, 0.0);
  m.cells.drag_explicit.assign(3 * grid_cells, 0.0);
  return m;
}

ExchangeOptions ExchangeOptions::from_config(const config::Config& cfg) {
  ExchangeOptions o;
  // The method's parameter block: coupling.<method>.<parameter> (the schema's keys of the
  // same table, libs/runconfig).
  const std::string name = cfg.get_string("coupling.mapping");
  MappingParams params;
  if (const MappingMethod* method = builtin_mappings().find(name)) {
    for (const auto& spec : method->params) {
      const std::string key = "coupling." + name + "." + spec.name;
      params[spec.name] =
          spec.integer ? static_cast<double>(cfg.get_int(key)) : cfg.get_double(key);
    }
  }
  o.mapping = mapping_options(name, params);  // an unknown name: the error lists the valid
  o.mapping.interpolate_with_weights = cfg.get_string("coupling.interpolation") == "mapping";
  const auto f = cfg.get_int3("coupling.coarsening");
  o.coarsening.factor = {static_cast<std::uint32_t>(f[0]), static_cast<std::uint32_t>(f[1]),
                         static_cast<std::uint32_t>(f[2])};
  o.coarsening.weighting = cfg.get_string("coupling.coarse_weighting") == "length_scale"
                               ? Coarsening::Weighting::kLengthScale
                               : Coarsening::Weighting::kUniform;
  o.min_gas_fraction = cfg.get_double("coupling.min_gas_fraction");
  return o;
}

ExchangeStep::ExchangeStep(const v1::GridDescriptor& g, ExchangeOptions options,
                           GasGridReport report, std::unique_ptr<drag::DragLaw> law)
    : grid_(std::make_unique<CouplingGrid>(
          Eigen::Vector3d(g.lower(0), g.lower(1), g.lower(2)),
          Eigen::Vector3d(g.upper(0), g.upper(1), g.upper(2)),
          std::array<std::uint32_t, 3>{g.cells(0), g.cells(1), g.cells(2)})),
      options_(std::move(options)),
      open_cells_(std::move(report.open_cells)),
      law_(std::move(law)) {
  auto& c = options_.coarsening;
  if (!c.active()) return;
  try {
    coarse_ = std::make_unique<CouplingGrid>(coarsen(*grid_, c.factor));
  } catch (const std::invalid_argument& e) {
    throw RunFailure{"coupler", 0, e.what(), kFailure};
  }
  // The fluid cells and walls as the gas solver reports them: no share lands in a solid
  // cell or across a wall.
  try {
    auto walls = std::make_shared<const GasWalls>(*grid_, open_cells_, report.wall_faces);
    if (walls->any()) {
      c.open = walls->open();
      c.wall_between = [walls](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        return walls->between(a, b);
      };
      walls_ = std::move(walls);
    }
  } catch (const std::invalid_argument& e) {
    throw RunFailure{"cfd-node", 0, e.what(), kFailure};
  }
  std::cerr << "[coupler] coupling grid " << coarse_->cells()[0] << " x " << coarse_->cells()[1]
            << " x " << coarse_->cells()[2] << " cells (fluid grid coarsened by " << c.factor[0]
            << " x " << c.factor[1] << " x " << c.factor[2] << ")\n";
}

// Fluid-grid weights of the particles into w (its storage reused where the mapping can):
// the mapping on the coupling grid, spread over the fluid cells when the coupling grid is
// coarser (coupling.coarsening).
void ExchangeStep::weights_into(const ParticleView& pv, ParticleWeights& w) const {
  if (coarse_) {
    w = map_particles_coarse(*grid_, *coarse_, pv, options_.mapping, options_.coarsening);
  } else {
    map_particles(*grid_, pv, options_.mapping, w);
    redirect_solid_shares(*grid_, open_cells_, pv, w);
  }
}

// With a coarse coupling grid, trilinear interpolation of the gas runs on the gas averaged
// over each coarse cell (the fluid cells can be smaller than a particle).
std::optional<ExchangeStep::CoarseGas> ExchangeStep::on_coarse(const GasView& gv, bool gradient,
                                                               bool temperature) const {
  if (!coarse_ || options_.mapping.interpolate_with_weights) return std::nullopt;
  std::optional<CoarseGas> out(CoarseGas{{}, {}, {}, gv});
  const auto& c = options_.coarsening;
  restrict_to_coarse(*grid_, *coarse_, c, gv.velocity, 3, out->velocity);
  out->view.velocity = out->velocity;
  if (gradient) {
    restrict_to_coarse(*grid_, *coarse_, c, gv.pressure_gradient, 3, out->gradient);
    out->view.pressure_gradient = out->gradient;
  }
  if (temperature) {
    if (!gv.temperature.empty()) {
      restrict_to_coarse(*grid_, *coarse_, c, gv.temperature, 1, out->temperature);
    }
    out->view.temperature = out->temperature;
  }
  return out;
}

void ExchangeStep::warn_clamp(const CellFields& cells, std::uint64_t step) {
  if (cells.clamped_cells > warned_clamp_) {
    warned_clamp_ = cells.clamped_cells;
    std::cerr << "[coupler] step " << step << ": " << cells.clamped_cells
              << " cells had gas fraction below coupling.min_gas_fraction (lowest "
              << cells.min_gas_fraction << ") and were raised to it\n";
  }
}

Mapped ExchangeStep::forces(const ParticleView& pv, const GasView& gv, std::uint64_t step,
                            std::span<double> force, ParticleTerms& terms, bool cell_terms) {
  const auto t_map = Clock::now();
  auto t_drag = t_map;
  Mapped m;
  std::vector<double> drag_only;  // drag part of the forces, for the third-law sums
  try {
    if (auto kept = cache_.take(step, pv.size(), grid_->size())) {
      m = std::move(*kept);
    } else {
      weights_into(pv, m.weights);
      map_gas_fraction(*grid_, pv, m.weights, options_.min_gas_fraction, m.cells);
    }
    t_drag = Clock::now();
    drag_only.resize(cell_terms ? force.size() : 0);
    const auto cg = on_coarse(gv, true, true);
    compute_forces({.grid = *grid_,
                    .particles = pv,
                    .weights = m.weights,
                    .gas = gv,
                    .law = *law_,
                    .cells = m.cells,
                    .force = force,
                    .k_p = terms.kp,
                    .reynolds = terms.reynolds,
                    .gas_temperature = terms.gas_temperature,
                    .interpolate_with_weights = options_.mapping.interpolate_with_weights,
                    .drag_force = drag_only,
                    .interp_grid = cg ? coarse_.get() : nullptr,
                    .interp_gas = cg ? &cg->view : nullptr,
                    .cell_terms = cell_terms});
  } catch (const std::exception& e) {
    throw RunFailure{"coupler", step, e.what(), kFailure};
  }
  if (cell_terms) {
    m.third_law = momentum_exchange(*grid_, gv, m.cells, drag_only);
  }
  m.mapping_s = seconds(t_drag - t_map);
  m.drag_s = seconds(Clock::now() - t_drag);
  warn_clamp(m.cells, step);
  return m;
}

Mapped ExchangeStep::cell_terms_after(const ParticleView& pv, const GasView& gv, std::uint64_t step,
                                      std::span<const double> kp, Mapped reuse,
                                      bool third_law_due) {
  const auto t_map = Clock::now();
  auto t_drag = t_map;
  Mapped m;
  m.weights = std::move(reuse.weights);  // its storage is reused
  m.cells = std::move(reuse.cells);
  std::vector<double> drag_only;
  try {
    cache_.clear();
    weights_into(pv, m.weights);
    t_drag = Clock::now();
    // The gas fraction and the drag terms in one pass over the weights (timed as drag).
    map_gas_fraction(*grid_, pv, m.weights, options_.min_gas_fraction, m.cells, kp);
    // The third-law sums (drag_only: the gas interpolated at every particle) are only
    // written with an output frame (exchange.csv): computed when one follows this step.
    drag_only.resize(third_law_due ? 3 * pv.size() : 0);
    const auto cg = third_law_due ? on_coarse(gv, false, false) : std::nullopt;
    drag_at_particles(*grid_, pv, m.weights, kp, gv, options_.mapping.interpolate_with_weights,
                      drag_only, cg ? coarse_.get() : nullptr, cg ? &cg->view : nullptr);
  } catch (const std::exception& e) {
    throw RunFailure{"coupler", step, e.what(), kFailure};
  }
  if (third_law_due) {
    m.third_law = momentum_exchange(*grid_, gv, m.cells, drag_only);
  }
  m.mapping_s = seconds(t_drag - t_map);
  m.drag_s = seconds(Clock::now() - t_drag);
  warn_clamp(m.cells, step);
  return m;
}

std::vector<double> ExchangeStep::force_at_end(const ParticleView& pv, const GasView& gv,
                                               std::span<const double> prev_velocity,
                                               std::span<const double> prev_gradient,
                                               const Mapped& now) const {
  if (prev_velocity.size() != gv.velocity.size()) {
    return {};
  }
  std::vector<double> u(gv.velocity.size()), gp(gv.pressure_gradient.size());
  for (std::size_t k = 0; k < u.size(); ++k) {
    u[k] = 2.0 * gv.velocity[k] - prev_velocity[k];
    gp[k] = 2.0 * gv.pressure_gradient[k] - prev_gradient[k];
  }
  GasView ext = gv;
  ext.velocity = u;
  ext.pressure_gradient = gp;
  ext.temperature = {};
  CellFields scratch;  // the cell terms of this evaluation are not sent
  scratch.gas_fraction = now.cells.gas_fraction;
  scratch.drag_implicit.assign(now.cells.drag_implicit.size(), 0.0);
  scratch.drag_explicit.assign(now.cells.drag_explicit.size(), 0.0);
  const std::size_t n = pv.size();
  std::vector<double> f(3 * n), kp(n), re(n), tg(n);
  const auto cg = on_coarse(ext, true, false);
  compute_forces({.grid = *grid_,
                  .particles = pv,
                  .weights = now.weights,
                  .gas = ext,
                  .law = *law_,
                  .cells = scratch,
                  .force = f,
                  .k_p = kp,
                  .reynolds = re,
                  .gas_temperature = tg,
                  .interpolate_with_weights = options_.mapping.interpolate_with_weights,
                  .interp_grid = cg ? coarse_.get() : nullptr,
                  .interp_gas = cg ? &cg->view : nullptr});
  return f;
}

std::vector<double> ExchangeStep::gas_fraction(const ParticleView& pv) const {
  ParticleWeights w;
  weights_into(pv, w);
  CellFields cells;
  map_gas_fraction(*grid_, pv, w, options_.min_gas_fraction, cells);
  return cells.gas_fraction;
}

bool complete_state(v1::ParticleState& s, v1::ParticleState& previous, std::uint64_t step) {
  if (!s.properties_unchanged()) {
    return false;
  }
  if (previous.count() != s.count() || previous.id_size() != static_cast<int>(s.count())) {
    throw RunFailure{"dem-node", step,
                     "particle_state.properties_unchanged is set for " + std::to_string(s.count()) +
                         " particles, but its previous state had " +
                         std::to_string(previous.count()),
                     kFailure};
  }
  s.mutable_id()->Swap(previous.mutable_id());
  s.mutable_diameter()->Swap(previous.mutable_diameter());
  s.mutable_density()->Swap(previous.mutable_density());
  s.clear_properties_unchanged();
  return true;
}

ParticleView view_of(const v1::ParticleState& p) {
  const auto n = static_cast<std::size_t>(p.count());
  return {{p.id().data(), n},
          {p.position().data(), 3 * n},
          {p.velocity().data(), 3 * n},
          {p.diameter().data(), n}};
}

GasView view_of(const v1::GasFields& g) {
  return {{g.velocity().data(), static_cast<std::size_t>(g.velocity_size())},
          {g.pressure_gradient().data(), static_cast<std::size_t>(g.pressure_gradient_size())},
          {g.temperature().data(), static_cast<std::size_t>(g.temperature_size())},
          g.density(),
          g.viscosity()};
}

}  // namespace wurster::coupler
