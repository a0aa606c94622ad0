// The sequential scheme: DEM, then CFD on the particles after the DEM step.
#include <algorithm>

#include "wurster/coupler/coupling_scheme.hpp"

namespace wurster::coupler {

namespace {

class Sequential final : public CouplingScheme {
 public:
  [[nodiscard]] bool gas_sees_start() const override { return false; }

  StepReplies advance(StepIo& io, v1::Envelope dem_request, Mapped start) override {
    StepReplies r;
    auto t0 = Clock::now();
    const std::size_t n = io.pv.size();
    io.dem.send(std::move(dem_request));
    r.dem = io.dem.merge(std::move(io.session.await_ranks(
        {{v1::ROLE_DEM, v1::Envelope::kParticleState}}, io.stop)[v1::ROLE_DEM]));
    const bool carried = take_particle_state(io, r.dem);
    io.timings.dem += seconds(Clock::now() - t0);
    io.timings.dem_busy += r.dem.busy_seconds();
    add_phases(io.timings, "dem", r.dem.phase_seconds());
    // CFD sees the particles after this step's DEM advance.
    t0 = Clock::now();
    const auto& np = r.dem.particle_state();
    const ParticleView after = view_of(np);
    const bool same_particles =
        carried || (after.size() == n &&
                    std::equal(np.id().begin(), np.id().end(), io.particles.id().begin()));
    if (same_particles) {
      // The particles as they are now, with the K_p each felt during the step.
      r.sent = io.exchange.cell_terms_after(after, io.gv, io.step, io.terms.kp, std::move(start),
                                            io.frame_follows);
    } else {
      std::vector<double> force(3 * after.size());
      ParticleTerms terms;
      terms.resize(after.size());
      r.sent = io.exchange.forces(after, io.gv, io.step, force, terms, true);
    }
    io.timings.mapping += r.sent.mapping_s;
    io.timings.drag += r.sent.drag_s;
    auto request = io.gas_request(after, r.sent);
    if (same_particles) {
      // The next step starts from exactly these particles: it reuses this mapping.
      io.exchange.cache().keep(io.step + 1, std::move(r.sent.weights), r.sent.cells);
    }
    io.timings.exchange += seconds(Clock::now() - t0);
    t0 = Clock::now();
    io.cfd.send(std::move(request));
    r.cfd = io.cfd.merge(std::move(
        io.session.await_ranks({{v1::ROLE_CFD, v1::Envelope::kGasFields}}, io.stop)[v1::ROLE_CFD]));
    io.timings.cfd += seconds(Clock::now() - t0);
    io.timings.cfd_busy += r.cfd.busy_seconds();
    add_phases(io.timings, "cfd", r.cfd.phase_seconds());
    return r;
  }
};

}  // namespace

SchemeRegistry::Entry sequential_scheme() {
  return {"sequential",
          "DEM first, with the gas of the start of the step; then the particles are mapped "
          "again where the DEM step left them (with the drag coefficient each felt) and CFD "
          "advances on those cells; then drying. The gas always sees the current particles.",
          [] { return std::unique_ptr<CouplingScheme>(std::make_unique<Sequential>()); }};
}

}  // namespace wurster::coupler
