#include "wurster/analysis/pept_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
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

// Reads data lines of a delimited file: calls on_line(fields, line_number).
template <typename F>
void for_each_data_line(const std::string& path, const std::string& delimiter_setting, F on_line) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot open");
  }
  std::string line;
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
      continue;
    }
    in_header = false;
    if (delimiter == 0) {
      delimiter = detect_delimiter(delimiter_setting, line);
    }
    on_line(split_fields(line, delimiter), number);
  }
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

Track read_pept_locations(const std::string& path, const PeptParams& params) {
  Track track;
  static const char* names[5] = {"t", "x", "y", "z", "error"};
  std::size_t last_line = 0;
  for_each_data_line(
      path, params.delimiter, [&](const std::vector<std::string>& fields, std::size_t line) {
        ++track.lines_read;
        std::array<double, 5> v{0.0, 0.0, 0.0, 0.0, 0.0};
        for (std::size_t c = 0; c < 5; ++c) {
          if (params.columns[c] >= 0) {
            v[c] = field_value(path, fields, line, params.columns[c], names[c]);
          }
        }
        const double t = v[0] * params.time_unit;
        if (!track.time.empty() && !(t > track.time.back())) {
          throw ParseError(path, line, static_cast<std::size_t>(params.columns[0]) + 1, "t",
                           "time " + fields[static_cast<std::size_t>(params.columns[0])] +
                               " does not increase (previous data line " +
                               std::to_string(last_line) + ")");
        }
        const double error = v[4] * params.length_unit;
        if (params.max_error > 0.0 && error > params.max_error) {
          ++track.dropped_error;
          return;
        }
        last_line = line;
        // File coordinates relative to the vessel origin, then mapped onto vessel axes.
        const std::array<double, 3> rel{v[1] - params.origin[0], v[2] - params.origin[1],
                                        v[3] - params.origin[2]};
        track.time.push_back(t);
        for (std::size_t k = 0; k < 3; ++k) {
          const int a = params.axes[k];
          const double sign = a < 0 ? -1.0 : 1.0;
          track.position.push_back(sign * rel[static_cast<std::size_t>(std::abs(a) - 1)] *
                                   params.length_unit);
        }
        track.error.push_back(error);
      });
  if (track.time.empty()) {
    throw InputError(path + ": no data lines (after the error filter)");
  }
  return track;
}

Track resample(const Track& in, double interval, double max_gap) {
  if (interval <= 0.0 || in.time.size() < 2) {
    return in;
  }
  Track out;
  out.lines_read = in.lines_read;
  out.dropped_error = in.dropped_error;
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

void feed_track(const Track& track, double diameter, double max_gap, Analyzer& analyzer) {
  const std::size_t n = track.time.size();
  const std::uint64_t id = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool has_prev = i > 0 && track.time[i] - track.time[i - 1] <= max_gap;
    const bool has_next = i + 1 < n && track.time[i + 1] - track.time[i] <= max_gap;
    const std::size_t a = has_prev ? i - 1 : i;
    const std::size_t b = has_next ? i + 1 : i;
    std::array<double, 3> v{0.0, 0.0, 0.0};
    const double dt = track.time[b] - track.time[a];
    if (dt > 0.0) {
      for (std::size_t c = 0; c < 3; ++c) {
        v[c] = (track.position[3 * b + c] - track.position[3 * a + c]) / dt;
      }
    }
    FrameView f;
    f.time = track.time[i];
    f.id = std::span<const std::uint64_t>(&id, 1);
    f.position = std::span<const double>(track.position).subspan(3 * i, 3);
    f.velocity = std::span<const double>(v);
    f.diameter = std::span<const double>(&diameter, 1);
    analyzer.add_frame(f);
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
