#pragma once
// PEPT input: delimited text files of tracer locations (t, x, y, z, error per line) and
// of list-mode lines of response (t, x1, y1, z1, x2, y2, z2).
//
// Text rules: lines starting with '#' or '%' and blank lines are skipped; leading lines
// that do not start with a number are a header; fields are split by the delimiter
// (auto: ',' if the first data line has one, else ';' if it has one, else tabs/blanks).
// Any field that does not parse, a missing column or time going backwards is a
// ParseError naming the file, the line and the column.

#include <array>
#include <string>
#include <vector>

#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/params.hpp"

namespace wurster::analysis {

/// A tracer track in vessel coordinates (m, s).
struct Track {
  std::vector<double> time;       ///< s, ascending
  std::vector<double> position;   ///< [3n] m
  std::vector<double> error;      ///< [n] m (0 when the file has no error column)
  std::size_t lines_read = 0;     ///< data lines in the file
  std::size_t dropped_error = 0;  ///< locations dropped by pept.max_error_mm
  std::uint64_t label = 0;        ///< tracer label (0 without a label column)
};

/// check_pept_input refuses files with fewer locations (no velocities, regions or cycles).
inline constexpr std::size_t kMinPeptLocations = 10;

/// Reads a location file into one track per tracer label (the label column from
/// pept.label_column or a header column named label; without one, a single track), maps
/// it to vessel axes/origin/units and filters by error. Header names t, x, y, z, error,
/// label (any order, units in brackets ignored) place the columns unless pept.columns is
/// given. Time must increase within each tracer.
std::vector<Track> read_pept_tracks(const std::string& path, const PeptParams& params);

/// The same for a file of one tracer (InputError when it holds several labels).
Track read_pept_locations(const std::string& path, const PeptParams& params);

/// What the analysis may read from: InputError for fewer than kMinPeptLocations locations,
/// and for units that do not fit the vessel, naming the likely unit: when
/// every location lies within 1 % of the vessel's size of its origin or beyond 3 times it
/// (length unit), or when the median speed exceeds 50 m/s (time unit); returns warnings
/// (a median speed below 1 mm/s).
std::vector<std::string> check_pept_input(const std::vector<Track>& tracks,
                                          const PeptParams& params, const GeometryParams& g,
                                          const std::string& path);

/// Feeds the tracks to the analyser as particles with their labels as ids, in frames of
/// the tracers located at each time (the resampled tracks share one time grid).
void feed_tracks(const std::vector<Track>& tracks, double diameter, double max_gap,
                 Analyzer& analyzer);

/// Resamples to a fixed interval by linear interpolation; never across gaps > max_gap.
/// Throws InputError for a time 2^53 or more intervals from 0.
Track resample(const Track& track, double interval, double max_gap);

/// A line of response.
struct Lor {
  double t = 0.0;             ///< s
  std::array<double, 3> a{};  ///< one end, m
  std::array<double, 3> b{};  ///< other end, m
};

/// Reads list-mode LORs (t, x1, y1, z1, x2, y2, z2) with the locator's units.
std::vector<Lor> read_lors(const std::string& path, const LocatorParams& params);

/// Splits a delimited line into fields (exposed for tests).
std::vector<std::string> split_fields(const std::string& line, char delimiter);

}  // namespace wurster::analysis
