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
};

/// Reads a location file, maps it to vessel axes/origin/units and filters by error.
Track read_pept_locations(const std::string& path, const PeptParams& params);

/// Resamples to a fixed interval by linear interpolation; never across gaps > max_gap.
/// Throws InputError for a time 2^53 or more intervals from 0.
Track resample(const Track& track, double interval, double max_gap);

/// Feeds a track to the analyser as frames of one particle (id 0); velocity by central
/// differences within each gap-free segment.
void feed_track(const Track& track, double diameter, double max_gap, Analyzer& analyzer);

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
