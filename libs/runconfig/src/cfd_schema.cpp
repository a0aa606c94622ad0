// Config keys of the cfd section.
#include "sections.hpp"

namespace wurster::runconfig::sections {

using config::Schema;

void add_cfd(Schema& s) {
  s.add_choice("cfd.backend", "prescribed", {"prescribed"},
               "Gas solver backend: prescribed = analytic gas field (no solve)");
  const config::When prescribed{"cfd.backend", "prescribed"};
  s.add_choice("cfd.prescribed.profile", "uniform", {"uniform", "pipe_poiseuille"},
               "Prescribed velocity: uniform, or laminar pipe flow along z around x = y = 0")
      .when = prescribed;
  s.add_vec3("cfd.prescribed.velocity", {0.0, 0.0, 0.0}, "m/s", "Gas velocity of the uniform profile")
      .when = prescribed;
  s.add_double("cfd.prescribed.mean_velocity", 1.0, "m/s",
               "Mean axial velocity of the pipe_poiseuille profile (centre: twice this)")
      .when = prescribed;
  s.add_double("cfd.prescribed.pipe_radius", 0.025, "m", "Pipe radius of the pipe_poiseuille profile",
               0.0)
      .when = prescribed;
  s.add_double("cfd.prescribed.temperature", 293.15, "K", "Gas temperature", 0.0).when = prescribed;
  s.add_double("cfd.prescribed.vapour_fraction", 0.0, "", "Vapour mass fraction of the gas", 0.0,
               1.0)
      .when = prescribed;
}

void check_cfd(const config::Config& /*cfg*/) {}

}  // namespace wurster::runconfig::sections
