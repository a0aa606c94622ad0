#include "wurster/coupler/timings.hpp"

#include <algorithm>
#include <ostream>
#include <sstream>

namespace wurster::coupler {

std::vector<std::pair<std::string, double>> timing_rows(const Timings& t) {
  std::vector<std::pair<std::string, double>> rows{
      {"dem", t.dem},
      {"cfd", t.cfd},
      {"drying", t.drying},
      {"exchange", t.exchange},
      {"output", t.output},
      {"checkpoint", t.checkpoint},
      {"total", t.total},
      {"mapping", t.mapping},
      {"drag", t.drag},
      {"dem_busy", t.dem_busy},
      {"cfd_busy", t.cfd_busy},
      {"drying_busy", t.drying_busy},
      {"dem_cfd_side_by_side", t.side_by_side}};  // parallel scheme (else 0)
  for (const auto& [name, s] : t.phases) rows.emplace_back(name, s);
  return rows;
}

void log_breakdown(const Timings& t, std::ostream& os) {
  // The coupling steps' wall time: the round trips plus the coupler's exchange work
  // (output and checkpoints are outside the step and listed apart).
  const double step = t.dem + t.cfd + t.drying + t.exchange;
  if (step <= 0.0 || t.steps == 0) {
    return;
  }
  const bool parallel = t.side_by_side > 0.0;
  // Parallel scheme: `dem` is the round trip of both solvers, covering their side-by-side time.
  const double transport =
      (parallel ? std::max(0.0, t.dem - t.side_by_side)
                : std::max(0.0, t.dem - t.dem_busy) + std::max(0.0, t.cfd - t.cfd_busy)) +
      std::max(0.0, t.drying - t.drying_busy);
  const double packing = std::max(0.0, t.exchange - t.mapping - t.drag);
  const double coupler = t.exchange + transport;
  auto part = [&](const char* name, double v) {
    std::ostringstream p;
    p.precision(4);
    p << name << ' ' << v << " s (" << 100.0 * v / step << " %)";
    return p.str();
  };
  os << "[coupler] breakdown of " << t.steps << " coupling steps, " << step << " s ("
     << 1e3 * step / static_cast<double>(t.steps) << " ms/step): " << part("DEM", t.dem_busy)
     << ", " << part("CFD", t.cfd_busy);
  if (parallel) {
    // The two overlap: what the step waited for is the longer of them each step.
    os << " (side by side: " << part("DEM and CFD together", t.side_by_side) << ", overlap "
       << std::max(0.0, t.dem_busy + t.cfd_busy - t.side_by_side) << " s)";
  }
  os << ", " << part("drying", t.drying_busy) << ", " << part("mapping", t.mapping) << ", "
     << part("drag", t.drag) << ", " << part("message packing", packing) << ", "
     << part("transport", transport) << "; output " << t.output << " s and checkpoints "
     << t.checkpoint << " s outside the steps\n";
  os << "[coupler] coupler work + exchanges (mapping, drag, packing, transport): "
     << 100.0 * coupler / step << " % of the coupling steps' wall time\n";
}

std::vector<double> timings_state(const Timings& t, double checkpoint, double total) {
  return {t.dem,
          t.cfd,
          t.drying,
          t.exchange,
          t.output,
          checkpoint,
          total,
          t.mapping,
          t.drag,
          t.dem_busy,
          t.cfd_busy,
          t.drying_busy,
          static_cast<double>(t.steps),
          t.side_by_side};
}

double restore_timings(Timings& t, std::span<const double> s) {
  if (s.size() == 13 || s.size() == 14) {
    // (14: with side_by_side; a checkpoint of 13 predates it and its dem_busy held the
    // side-by-side time of the parallel scheme.)
    t.side_by_side = s.size() == 14 ? s[13] : 0.0;
    t.mapping = s[7];
    t.drag = s[8];
    t.dem_busy = s[9];
    t.cfd_busy = s[10];
    t.drying_busy = s[11];
    t.steps = static_cast<std::uint64_t>(s[12]);
    t.dem = s[0];
    t.cfd = s[1];
    t.drying = s[2];
    t.exchange = s[3];
  }
  if (s.size() == 7 || s.size() == 13 || s.size() == 14) {
    // (A checkpoint of 7 values predates the breakdown's parts: the round trips then
    // count from the restart, like the breakdown; output, checkpoints and the total
    // span the whole run.)
    t.output = s[4];
    t.checkpoint = s[5];
    return s[6];
  }
  return 0.0;
}

}  // namespace wurster::coupler
