#include "wurster/cfd/backend.hpp"

#include <algorithm>
#include <stdexcept>

namespace wurster::cfd {

std::string Backend::summary(std::initializer_list<Diagnostic::Topic> topics) const {
  std::string text;
  for (const auto& d : diagnostics()) {
    if (topics.size() == 0 || std::find(topics.begin(), topics.end(), d.topic) != topics.end()) {
      text += d.text;
    }
  }
  return text;
}

void BackendRegistry::add(Entry entry) {
  if (entry.info.name.empty() || !entry.factory) {
    throw std::logic_error("cfd backend registry: entry needs a name and a factory");
  }
  if (find(entry.info.name) != nullptr) {
    throw std::logic_error("cfd backend '" + entry.info.name + "' registered twice");
  }
  entries_.push_back(std::move(entry));
}

const BackendRegistry::Entry* BackendRegistry::find(const std::string& name) const {
  for (const auto& e : entries_) {
    if (e.info.name == name) {
      return &e;
    }
  }
  return nullptr;
}

std::unique_ptr<Backend> BackendRegistry::create(const std::string& name) const {
  const Entry* entry = find(name);
  if (entry == nullptr) {
    throw std::invalid_argument("unknown cfd backend '" + name + "'; valid: " + names());
  }
  return entry->factory();
}

std::string BackendRegistry::names() const {
  std::string out;
  for (const auto& e : entries_) {
    out += (out.empty() ? "" : ", ") + e.info.name;
  }
  return out;
}

void register_builtin_backends(BackendRegistry& registry) {
  visit_backends([&registry](const BackendInfo& info, const auto* tag) {
    registry.add({info, [tag] { return create_backend(tag); }});
  });
}

std::unique_ptr<Backend> create_backend(const PrescribedBackend* /*tag*/) {
  return std::make_unique<PrescribedBackend>();
}

v1::GasFields PrescribedBackend::init(const config::Config& cfg) {
  const auto lo = cfg.get_vec3("grid.lower");
  const auto hi = cfg.get_vec3("grid.upper");
  const auto n = cfg.get_int3("grid.cells");
  const auto g = cfg.get_vec3("gravity");
  const double rho = cfg.get_double("gas.density");
  const double mu = cfg.get_double("gas.viscosity");
  auto* grid = fields_.mutable_grid();
  for (int d = 0; d < 3; ++d) {
    grid->add_lower(lo[d]);
    grid->add_upper(hi[d]);
    grid->add_cells(static_cast<std::uint32_t>(n[d]));
  }
  fields_.set_density(rho);
  fields_.set_viscosity(mu);
  const std::string profile = cfg.get_string("cfd.prescribed.profile");
  const auto u = cfg.get_vec3("cfd.prescribed.velocity");
  const double u_mean = cfg.get_double("cfd.prescribed.mean_velocity");
  const double radius = cfg.get_double("cfd.prescribed.pipe_radius");
  const double temperature = cfg.get_double("cfd.prescribed.temperature");
  const double vapour = cfg.get_double("cfd.prescribed.vapour_fraction");
  const double h[3] = {(hi[0] - lo[0]) / static_cast<double>(n[0]),
                       (hi[1] - lo[1]) / static_cast<double>(n[1]),
                       (hi[2] - lo[2]) / static_cast<double>(n[2])};
  for (std::int64_t k = 0; k < n[2]; ++k) {
    for (std::int64_t j = 0; j < n[1]; ++j) {
      for (std::int64_t i = 0; i < n[0]; ++i) {
        const double x = lo[0] + (static_cast<double>(i) + 0.5) * h[0];
        const double y = lo[1] + (static_cast<double>(j) + 0.5) * h[1];
        double vel[3] = {u[0], u[1], u[2]};
        double dpdz_flow = 0.0;
        if (profile == "pipe_poiseuille") {
          // Hagen-Poiseuille: u_z = 2 U_mean (1 - r^2/R^2) inside, 0 outside;
          // dp/dz = -8 mu U_mean / R^2 drives it.
          const double r2 = (x * x + y * y) / (radius * radius);
          vel[0] = vel[1] = 0.0;
          vel[2] = r2 < 1.0 ? 2.0 * u_mean * (1.0 - r2) : 0.0;
          dpdz_flow = -8.0 * mu * u_mean / (radius * radius);
        }
        for (int d = 0; d < 3; ++d) {
          fields_.add_velocity(vel[d]);
          fields_.add_pressure_gradient(rho * g[d] + (d == 2 ? dpdz_flow : 0.0));
        }
        fields_.add_temperature(temperature);
        fields_.add_vapour_fraction(vapour);
      }
    }
  }
  v1::GasFields ready = fields_;
  ready.set_inlet_temperature(temperature);  // the prescribed gas is the air let in
  ready.set_inlet_vapour_fraction(vapour);
  return ready;
}

v1::GasFields PrescribedBackend::advance(const v1::CfdAdvance& /*request*/) {
  // Prescribed flow does not respond to the particles (one-way coupling by design).
  return fields_;
}

}  // namespace wurster::cfd
