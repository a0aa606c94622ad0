#include "wurster/analysis/pept_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {
namespace {

bool is_comment_or_blank(const std::string& line) {
  const auto b = line.find_first_not_of(" \t\r");
  return b == std::string::npos || line[b] == '#' || line[b] == '%';
}

bool starts_with_number(const std::string& line) {
  const auto b = line.find_first_not_of(" \t\r");
  if (b == std::string::npos) {
    return false;
  }
  const char c = line[b];
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

char detect_delimiter(const std::string& setting, const std::string& first_data_line) {
  if (setting == ",") {
    return ',';
  }
  if (setting == ";") {
    return ';';
  }
  if (setting == "tab") {
    return '\t';
  }
  if (setting == "space") {
    return ' ';
  }
  if (first_data_line.find(',') != std::string::npos) {
    return ',';
  }
  if (first_data_line.find(';') != std::string::npos) {
    return ';';
  }
  return ' ';
}

// Reads data lines of a delimited file: calls on_line(fields, line_number). The last
// header line (non-numeric, before the first data line), split like the data, goes to
// on_header first (empty when there is none).
template <typename H, typename F>
void for_each_data_line(const std::string& path, const std::string& delimiter_setting, H on_header,
                        F on_line) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot open");
  }
  std::string line, header;
  std::size_t number = 0;
  bool in_header = true;
  char delimiter = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (is_comment_or_blank(line)) {
      continue;
    }
    if (in_header && !starts_with_number(line)) {
      header = line;
      continue;
    }
    if (delimiter == 0) {
      delimiter = detect_delimiter(delimiter_setting, line);
      on_header(header.empty() ? std::vector<std::string>{} : split_fields(header, delimiter));
    }
    in_header = false;
    on_line(split_fields(line, delimiter), number);
  }
}

template <typename F>
void for_each_data_line(const std::string& path, const std::string& delimiter_setting, F on_line) {
  for_each_data_line(
      path, delimiter_setting, [](const std::vector<std::string>&) {}, on_line);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// A header name without its unit ("t [ms]", "x(mm)", "Error" -> "t", "x", "error").
std::string column_name(const std::string& field) {
  std::string n;
  for (const char c : field) {
    if (c == ' ' || c == '[' || c == '(' || c == '/' || c == '_') break;
    n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return n;
}

double field_value(const std::string& path, const std::vector<std::string>& fields,
                   std::size_t line, int column, const char* name) {
  const auto c = static_cast<std::size_t>(column);
  if (c >= fields.size()) {
    throw ParseError(path, line, c + 1, name,
                     "missing: the line has " + std::to_string(fields.size()) + " field(s)");
  }
  const std::string& f = fields[c];
  const char* begin = f.data();
  const char* end = f.data() + f.size();
  if (begin != end && *begin == '+') {
    ++begin;
  }
  double v = 0.0;
  const auto r = std::from_chars(begin, end, v);
  if (f.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) {
    throw ParseError(path, line, c + 1, name, "'" + f + "' is not a number");
  }
  return v;
}

}  // namespace

std::vector<std::string> split_fields(const std::string& line, char delimiter) {
  std::vector<std::string> out;
  auto trim = [](const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos) {
      return std::string();
    }
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
  };
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) {
        ++i;
      }
      if (i >= line.size()) {
        break;
      }
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') {
        ++j;
      }
      out.push_back(line.substr(i, j - i));
      i = j;
    }
    return out;
  }
  std::size_t start = 0;
  while (true) {
    const auto pos = line.find(delimiter, start);
    out.push_back(
        trim(line.substr(start, pos == std::string::npos ? std::string::npos : pos - start)));
    if (pos == std::string::npos) {
      break;
    }
    start = pos + 1;
  }
  return out;
}

std::vector<Track> read_pept_tracks(const std::string& path, const PeptParams& params) {
  static const char* names[5] = {"t", "x", "y", "z", "error"};
  std::array<int, 5> columns = params.columns;
  int label_column = params.label_column;
  std::vector<Track> tracks;  // in order of first appearance
  std::vector<std::size_t> last_line;
  std::size_t lines = 0, dropped = 0;
  auto on_header = [&](const std::vector<std::string>& header) {
    // Header names (t, x, y, z, error, label in any order; units in brackets ignored) place
    // the columns unless pept.columns says where they are.
    std::array<int, 5> found{-1, -1, -1, -1, -1};
    int label = -1;
    for (std::size_t j = 0; j < header.size(); ++j) {
      const std::string n = column_name(header[j]);
      const int at = static_cast<int>(j);
      if (n == "t" || n == "time") found[0] = at;
      if (n == "x") found[1] = at;
      if (n == "y") found[2] = at;
      if (n == "z") found[3] = at;
      if (n == "error" || n == "err") found[4] = at;
      if (n == "label" || n == "tracer") label = at;
    }
    const bool named = found[0] >= 0 && found[1] >= 0 && found[2] >= 0 && found[3] >= 0;
    if (named && !params.columns_given) columns = found;
    if (label_column < 0) label_column = label;
  };
  auto on_line = [&](const std::vector<std::string>& fields, std::size_t line) {
    ++lines;
    std::array<double, 5> v{0.0, 0.0, 0.0, 0.0, 0.0};
    for (std::size_t c = 0; c < 5; ++c) {
      if (columns[c] >= 0) {
        v[c] = field_value(path, fields, line, columns[c], names[c]);
      }
    }
    std::uint64_t label = 0;
    if (label_column >= 0) {
      const double l = field_value(path, fields, line, label_column, "label");
      if (!(l >= 0.0) || l != std::floor(l) || l > 9.007199254740992e15) {
        throw ParseError(
            path, line, static_cast<std::size_t>(label_column) + 1, "label",
            "'" + fields[static_cast<std::size_t>(label_column)] + "' is not a whole number >= 0");
      }
      label = static_cast<std::uint64_t>(l);
    }
    std::size_t k = 0;
    while (k < tracks.size() && tracks[k].label != label) ++k;
    if (k == tracks.size()) {
      tracks.emplace_back().label = label;
      last_line.push_back(0);
    }
    Track& track = tracks[k];
    const double t = v[0] * params.time_unit;
    if (!track.time.empty() && !(t > track.time.back())) {
      throw ParseError(path, line, static_cast<std::size_t>(columns[0]) + 1, "t",
                       "time " + fields[static_cast<std::size_t>(columns[0])] +
                           " does not increase (previous data line " +
                           std::to_string(last_line[k]) +
                           (label_column >= 0 ? " of tracer " + std::to_string(label) : "") + ")");
    }
    const double error = v[4] * params.length_unit;
    if (params.max_error > 0.0 && error > params.max_error) {
      ++track.dropped_error;
      ++dropped;
      return;
    }
    last_line[k] = line;
    // File coordinates relative to the vessel origin, then mapped onto vessel axes.
    const std::array<double, 3> rel{v[1] - params.origin[0], v[2] - params.origin[1],
                                    v[3] - params.origin[2]};
    track.time.push_back(t);
    for (std::size_t q = 0; q < 3; ++q) {
      const int a = params.axes[q];
      const double sign = a < 0 ? -1.0 : 1.0;
      track.position.push_back(sign * rel[static_cast<std::size_t>(std::abs(a) - 1)] *
                               params.length_unit);
    }
    track.error.push_back(error);
  };
  for_each_data_line(path, params.delimiter, on_header, on_line);
  std::size_t kept = 0;
  for (auto& tr : tracks) {
    tr.lines_read = lines;
    kept += tr.time.size();
  }
  if (kept == 0) {
    throw InputError(path + ": no data lines" +
                     (dropped > 0 ? " after the error filter (" + std::to_string(dropped) +
                                        " dropped by pept.max_error_mm)"
                                  : std::string()));
  }
  return tracks;
}

Track read_pept_locations(const std::string& path, const PeptParams& params) {
  auto tracks = read_pept_tracks(path, params);
  if (tracks.size() != 1) {
    throw InputError(path + ": " + std::to_string(tracks.size()) +
                     " tracers (label column); read them with read_pept_tracks");
  }
  return std::move(tracks.front());
}

std::vector<std::string> check_pept_input(const std::vector<Track>& tracks,
                                          const PeptParams& params, const GeometryParams& g,
                                          const std::string& path) {
  std::vector<std::string> warnings;
  std::size_t kept = 0;
  for (const auto& tr : tracks) kept += tr.time.size();
  if (kept < kMinPeptLocations) {
    throw InputError(path + ": " + std::to_string(kept) + " location(s); at least " +
                     std::to_string(kMinPeptLocations) +
                     " are needed for velocities, regions and cycles");
  }
  // The vessel's size: its largest radius or height of the region a tracer can be in.
  const double size = std::max({0.5 * g.vessel_top_diameter, g.cone_height, g.gap + g.tube_length});
  double reach = 0.0;
  std::vector<double> speeds;
  for (const auto& tr : tracks) {
    for (std::size_t i = 0; i < tr.time.size(); ++i) {
      const double* p = tr.position.data() + 3 * i;
      reach = std::max(reach, std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
      if (i > 0) {
        const double* q = p - 3;
        const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                   (p[2] - q[2]) * (p[2] - q[2]));
        speeds.push_back(d / (tr.time[i] - tr.time[i - 1]));
      }
    }
  }
  const std::string lu = length_unit_name(params.length_unit);
  const std::string tu = time_unit_name(params.time_unit);
  // Positions: a tracer in the vessel reaches a good part of its size; all of them within
  // 1 % of it, or beyond 3 times it, is a length unit off by a factor of 10 or more.
  if (reach < 0.01 * size || reach > 3.0 * size) {
    std::string likely;
    for (const double u : {1.0, 1e-2, 1e-3, 1e-6}) {
      const double r = reach / params.length_unit * u;
      if (u != params.length_unit && r >= 0.05 * size && r <= 1.5 * size) {
        likely = "; with pept.length_unit = " + length_unit_name(u) + " they would reach " +
                 num(1e3 * r) + " mm";
        break;
      }
    }
    throw InputError(path + ": with pept.length_unit = " + lu + " the locations stay within " +
                     num(1e3 * reach) + " mm of the vessel origin, but the vessel is " +
                     num(1e3 * size) + " mm in size" + likely +
                     " (set pept.length_unit, or pept.origin if the file's origin is elsewhere)");
  }
  if (speeds.empty()) return warnings;
  std::vector<double> sorted = speeds;
  const auto at = [&](double f) {
    const auto k = static_cast<std::size_t>(f * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    return sorted[k];
  };
  const double median = at(0.5);
  // Pellets in a coater move at up to ~10 m/s (tube, fountain); location noise of ~1 mm
  // over ~1 ms adds ~1 m/s. A median above 50 m/s is a time unit too short by 10 or more;
  // one below 1 mm/s (a tracer that barely moves in a fluidized bed) likely too long.
  auto time_hint = [&](double factor_lo, double factor_hi) {
    for (const double u : {1.0, 1e-3, 1e-6}) {
      const double f = u / params.time_unit;  // speeds scale by 1/f
      if (u != params.time_unit && median / f >= factor_lo && median / f <= factor_hi) {
        return "; with pept.time_unit = " + time_unit_name(u) + " it would be " + num(median / f) +
               " m/s";
      }
    }
    return std::string();
  };
  if (median > 50.0) {
    throw InputError(path + ": with pept.time_unit = " + tu + " and pept.length_unit = " + lu +
                     " the tracer's median speed is " + num(median) +
                     " m/s, far above the ~0.01-10 m/s of pellets in a coater" +
                     time_hint(1e-3, 20.0) + " (set pept.time_unit)");
  }
  if (median < 1e-3) {
    warnings.push_back("with pept.time_unit = " + tu + " the tracer's median speed is only " +
                       num(median) + " m/s" + time_hint(1e-3, 20.0) + ": check pept.time_unit");
  }
  return warnings;
}

Track resample(const Track& in, double interval, double max_gap) {
  if (interval <= 0.0 || in.time.size() < 2) {
    return in;
  }
  Track out;
  out.lines_read = in.lines_read;
  out.dropped_error = in.dropped_error;
  out.label = in.label;
  std::size_t seg_begin = 0;
  const std::size_t n = in.time.size();
  for (std::size_t i = 1; i <= n; ++i) {
    if (i < n && in.time[i] - in.time[i - 1] <= max_gap) {
      continue;
    }
    // Segment [seg_begin, i): samples on the grid k * interval inside it.
    const double t0 = in.time[seg_begin];
    const double t1 = in.time[i - 1];
    // Grid indices k are doubles: from 2^53 on, k + 1 == k and the loop below never ends
    // (times of 1e90 ms: found by fuzz/fuzz_pept.cpp). No tracer is followed that long.
    constexpr double kExactIndices = 9007199254740992.0;  // 2^53
    if (std::max(std::abs(t0), std::abs(t1)) / interval >= kExactIndices) {
      throw InputError("PEPT time " + std::to_string(std::abs(t0) > std::abs(t1) ? t0 : t1) +
                       " s is too far from 0 to resample at " + std::to_string(interval) +
                       " s (pept.resample): more than 2^53 intervals");
    }
    std::size_t j = seg_begin;
    for (double k = std::ceil(t0 / interval); k * interval <= t1; k += 1.0) {
      const double t = k * interval;
      while (j + 1 < i && in.time[j + 1] < t) {
        ++j;
      }
      const std::size_t j1 = std::min(j + 1, i - 1);
      const double span = in.time[j1] - in.time[j];
      const double f = span > 0.0 ? std::clamp((t - in.time[j]) / span, 0.0, 1.0) : 0.0;
      out.time.push_back(t);
      for (std::size_t c = 0; c < 3; ++c) {
        out.position.push_back(in.position[3 * j + c] +
                               f * (in.position[3 * j1 + c] - in.position[3 * j + c]));
      }
      out.error.push_back(in.error[j] + f * (in.error[j1] - in.error[j]));
    }
    seg_begin = i;
  }
  return out;
}

void feed_tracks(const std::vector<Track>& tracks, double diameter, double max_gap,
                 Analyzer& analyzer) {
  // Velocities per track (central differences within gap-free segments), then frames in
  // time order holding every tracer located at that time.
  struct Sample {
    double t;
    std::uint64_t id;
    std::array<double, 3> p, v;
  };
  std::vector<Sample> all;
  for (const auto& track : tracks) {
    const std::size_t n = track.time.size();
    for (std::size_t i = 0; i < n; ++i) {
      const bool has_prev = i > 0 && track.time[i] - track.time[i - 1] <= max_gap;
      const bool has_next = i + 1 < n && track.time[i + 1] - track.time[i] <= max_gap;
      const std::size_t a = has_prev ? i - 1 : i;
      const std::size_t b = has_next ? i + 1 : i;
      Sample s{track.time[i], track.label, {}, {0.0, 0.0, 0.0}};
      const double dt = track.time[b] - track.time[a];
      for (std::size_t c = 0; c < 3; ++c) {
        s.p[c] = track.position[3 * i + c];
        if (dt > 0.0) s.v[c] = (track.position[3 * b + c] - track.position[3 * a + c]) / dt;
      }
      all.push_back(s);
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const Sample& x, const Sample& y) { return x.t < y.t; });
  std::vector<std::uint64_t> ids;
  std::vector<double> pos, vel, dia;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    ids.clear();
    pos.clear();
    vel.clear();
    while (j < all.size() && all[j].t == all[i].t) {
      ids.push_back(all[j].id);
      pos.insert(pos.end(), all[j].p.begin(), all[j].p.end());
      vel.insert(vel.end(), all[j].v.begin(), all[j].v.end());
      ++j;
    }
    dia.assign(ids.size(), diameter);
    FrameView f;
    f.time = all[i].t;
    f.id = ids;
    f.position = pos;
    f.velocity = vel;
    f.diameter = dia;
    analyzer.add_frame(f);
    i = j;
  }
}

std::vector<Lor> read_lors(const std::string& path, const LocatorParams& params) {
  std::vector<Lor> lors;
  static const char* names[7] = {"t", "x1", "y1", "z1", "x2", "y2", "z2"};
  for_each_data_line(path, "auto", [&](const std::vector<std::string>& fields, std::size_t line) {
    std::array<double, 7> v{};
    for (std::size_t c = 0; c < 7; ++c) {
      v[c] = field_value(path, fields, line, static_cast<int>(c), names[c]);
    }
    Lor l;
    l.t = v[0] * params.time_unit;
    if (!lors.empty() && l.t < lors.back().t) {
      throw ParseError(path, line, 1, "t", "time " + fields[0] + " goes backwards");
    }
    for (std::size_t k = 0; k < 3; ++k) {
      l.a[k] = v[1 + k] * params.length_unit;
      l.b[k] = v[4 + k] * params.length_unit;
    }
    lors.push_back(l);
  });
  if (lors.empty()) {
    throw InputError(path + ": no lines of response");
  }
  return lors;
}

}  // namespace wurster::analysis
