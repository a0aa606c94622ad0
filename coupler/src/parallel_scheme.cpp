// The parallel scheme: DEM and CFD advance at the same time on the data of the start of
// the step.
#include <algorithm>

#include "wurster/coupler/coupling_scheme.hpp"

namespace wurster::coupler {

namespace {

class Parallel final : public CouplingScheme {
 public:
  [[nodiscard]] bool gas_sees_start() const override { return true; }

  StepReplies advance(StepIo& io, v1::Envelope dem_request, Mapped start) override {
    StepReplies r;
    const auto t0 = Clock::now();
    io.dem.send(std::move(dem_request));
    io.cfd.send(io.gas_request(io.pv, start));
    auto both = io.session.await_ranks(
        {{v1::ROLE_DEM, v1::Envelope::kParticleState}, {v1::ROLE_CFD, v1::Envelope::kGasFields}},
        io.stop);
    r.dem = io.dem.merge(std::move(both[v1::ROLE_DEM]));
    r.cfd = io.cfd.merge(std::move(both[v1::ROLE_CFD]));
    take_particle_state(io, r.dem);
    io.timings.dem += seconds(Clock::now() - t0);
    // Both computed at once: the round trip covers the slower of the two; each side's own
    // busy time is kept too (the breakdown shows both and their overlap).
    io.timings.dem_busy += r.dem.busy_seconds();
    io.timings.cfd_busy += r.cfd.busy_seconds();
    add_phases(io.timings, "dem", r.dem.phase_seconds());
    add_phases(io.timings, "cfd", r.cfd.phase_seconds());
    io.timings.side_by_side += std::max(r.dem.busy_seconds(), r.cfd.busy_seconds());
    r.sent = std::move(start);
    return r;
  }
};

}  // namespace

SchemeRegistry::Entry parallel_scheme() {
  return {"parallel",
          "DEM and CFD advance at the same time, both on the data of the start of the step "
          "(the gas sees the particles where they were then); then drying. Each solver "
          "waits only for the slower of the two.",
          [] { return std::unique_ptr<CouplingScheme>(std::make_unique<Parallel>()); }};
}

}  // namespace wurster::coupler
