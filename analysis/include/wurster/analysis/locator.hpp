#pragma once
// Birmingham-method tracer location (Parker, Broadbent, Fowles, Hawkesworth, McNeil,
// Nucl. Instrum. Meth. A 326 (1993) 592). Consecutive slices of events_per_slice lines of
// response give one location each: the point minimising the sum of squared
// perpendicular distances to the lines is found (a 3x3 linear solve), the lines farthest
// from it are discarded, and this is repeated, keeping a geometrically decreasing
// fraction, until f_opt of the slice's lines are left. Scattered and random coincidences
// lie far from the tracer and are removed first.
// Error estimate: d_rms / sqrt(n_kept), with d_rms the RMS distance of the kept lines
// from the location (the standard error of a centroid of n_kept independent lines).

#include <vector>

#include "wurster/analysis/params.hpp"
#include "wurster/analysis/pept_reader.hpp"

namespace wurster::analysis {

/// One located tracer position.
struct Location {
  double t = 0.0;             ///< mean time of the slice's events, s
  std::array<double, 3> x{};  ///< position, m
  double error = 0.0;         ///< error estimate, m
  int events = 0;             ///< lines in the slice
  int kept = 0;               ///< lines used in the final iteration
};

/// Locates the tracer in every complete slice of `lors`.
std::vector<Location> locate(const std::vector<Lor>& lors, const LocatorParams& params);

/// Writes locations as a PEPT location file (t ms, x y z mm, error mm, comma separated)
/// that read_pept_locations reads with the default columns and units.
void write_locations(const std::string& path, const std::vector<Location>& locations);

}  // namespace wurster::analysis
