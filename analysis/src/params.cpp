#include "wurster/analysis/params.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <ostream>
#include <sstream>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) {
    return {};
  }
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

double parse_double(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  double v = 0.0;
  const auto* end = t.data() + t.size();
  const auto r = std::from_chars(t.data(), end, v);
  if (t.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) {
    throw InputError(key + ": '" + text + "' is not a number");
  }
  return v;
}

long long parse_int(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  long long v = 0;
  const auto* end = t.data() + t.size();
  const auto r = std::from_chars(t.data(), end, v);
  if (t.empty() || r.ec != std::errc() || r.ptr != end) {
    throw InputError(key + ": '" + text + "' is not an integer");
  }
  return v;
}

bool parse_bool(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  if (t == "true" || t == "1" || t == "yes" || t == "on") {
    return true;
  }
  if (t == "false" || t == "0" || t == "no" || t == "off") {
    return false;
  }
  throw InputError(key + ": '" + text + "' is not a boolean (true/false)");
}

std::vector<std::string> split_list(const std::string& text) {
  std::string t = trim(text);
  if (!t.empty() && t.front() == '[' && t.back() == ']') {
    t = t.substr(1, t.size() - 2);
  }
  std::vector<std::string> out;
  if (trim(t).empty()) {
    return out;
  }
  std::stringstream ss(t);
  std::string item;
  while (std::getline(ss, item, ',')) {
    out.push_back(trim(item));
  }
  return out;
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

double positive(const std::string& key, double v) {
  if (!(v > 0.0)) {
    throw InputError(key + ": must be > 0, got " + fmt(v));
  }
  return v;
}

double non_negative(const std::string& key, double v) {
  if (v < 0.0) {
    throw InputError(key + ": must be >= 0, got " + fmt(v));
  }
  return v;
}

double time_unit(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  if (t == "s") {
    return 1.0;
  }
  if (t == "ms") {
    return 1e-3;
  }
  if (t == "us") {
    return 1e-6;
  }
  throw InputError(key + ": unknown time unit '" + text + "'; valid: s, ms, us");
}

double length_unit(const std::string& key, const std::string& text) {
  const std::string t = trim(text);
  if (t == "m") {
    return 1.0;
  }
  if (t == "mm") {
    return 1e-3;
  }
  if (t == "cm") {
    return 1e-2;
  }
  if (t == "um") {
    return 1e-6;
  }
  throw InputError(key + ": unknown length unit '" + text + "'; valid: m, cm, mm, um");
}

}  // namespace

std::string time_unit_name(double f) {
  if (f == 1.0) {
    return "s";
  }
  if (f == 1e-6) {
    return "us";
  }
  return "ms";
}

std::string length_unit_name(double f) {
  if (f == 1.0) {
    return "m";
  }
  if (f == 1e-2) {
    return "cm";
  }
  if (f == 1e-6) {
    return "um";
  }
  return "mm";
}

namespace {

// A length parameter written in mm and stored in m.
template <typename Group>
ParamSpec length_mm(std::string key, std::string doc, Group AnalysisParams::*group,
                    double Group::*field, bool allow_zero) {
  return ParamSpec{
      key, "mm", std::move(doc),
      [key, group, field, allow_zero](AnalysisParams& p, const std::string& v) {
        const double x = parse_double(key, v);
        (p.*group).*field = 1e-3 * (allow_zero ? non_negative(key, x) : positive(key, x));
      },
      [group, field](const AnalysisParams& p) { return fmt(1e3 * ((p.*group).*field)); }};
}

template <typename Group>
ParamSpec seconds(std::string key, std::string doc, Group AnalysisParams::*group,
                  double Group::*field) {
  return ParamSpec{key, "s", std::move(doc),
                   [key, group, field](AnalysisParams& p, const std::string& v) {
                     (p.*group).*field = non_negative(key, parse_double(key, v));
                   },
                   [group, field](const AnalysisParams& p) { return fmt((p.*group).*field); }};
}

std::vector<ParamSpec> build_specs() {
  using P = AnalysisParams;
  std::vector<ParamSpec> s;
  s.push_back(length_mm("geometry.tube_diameter_mm", "Wurster tube diameter D_t", &P::geometry,
                        &GeometryParams::tube_diameter, false));
  s.push_back(length_mm("geometry.gap_mm", "partition gap H_p (distributor to tube bottom)",
                        &P::geometry, &GeometryParams::gap, false));
  s.push_back(length_mm("geometry.tube_length_mm", "Wurster tube length H_t", &P::geometry,
                        &GeometryParams::tube_length, false));
  s.push_back(length_mm("geometry.spray_height_mm", "spray cone height L", &P::geometry,
                        &GeometryParams::spray_height, false));
  s.push_back(ParamSpec{
      "geometry.spray_half_angle_deg", "deg", "spray cone half-angle theta",
      [](P& p, const std::string& v) {
        const double d = parse_double("geometry.spray_half_angle_deg", v);
        if (!(d > 0.0 && d < 90.0)) {
          throw InputError("geometry.spray_half_angle_deg: must be in (0, 90), got " + v);
        }
        p.geometry.spray_half_angle = d * std::numbers::pi / 180.0;
      },
      [](const P& p) { return fmt(p.geometry.spray_half_angle * 180.0 / std::numbers::pi); }});
  s.push_back(ParamSpec{"geometry.nozzle_mm", "mm", "spray cone apex (nozzle) x, y, z",
                        [](P& p, const std::string& v) {
                          const auto items = split_list(v);
                          if (items.size() != 3) {
                            throw InputError("geometry.nozzle_mm: needs 3 values, got '" + v + "'");
                          }
                          for (std::size_t i = 0; i < 3; ++i) {
                            p.geometry.nozzle[i] =
                                1e-3 * parse_double("geometry.nozzle_mm", items[i]);
                          }
                        },
                        [](const P& p) {
                          return "[" + fmt(1e3 * p.geometry.nozzle[0]) + ", " +
                                 fmt(1e3 * p.geometry.nozzle[1]) + ", " +
                                 fmt(1e3 * p.geometry.nozzle[2]) + "]";
                        }});
  s.push_back(ParamSpec{
      "geometry.spray_axis", "", "spray cone axis x, y, z (normalised on use; not zero)",
      [](P& p, const std::string& v) {
        const auto items = split_list(v);
        if (items.size() != 3) {
          throw InputError("geometry.spray_axis: needs 3 values, got '" + v + "'");
        }
        std::array<double, 3> a{};
        for (std::size_t i = 0; i < 3; ++i) a[i] = parse_double("geometry.spray_axis", items[i]);
        if (!(std::hypot(a[0], a[1], a[2]) > 0.0)) {
          throw InputError("geometry.spray_axis: must not be the zero vector, got '" + v + "'");
        }
        p.geometry.spray_axis = a;
      },
      [](const P& p) {
        const auto& a = p.geometry.spray_axis;
        return "[" + fmt(a[0]) + ", " + fmt(a[1]) + ", " + fmt(a[2]) + "]";
      }});
  s.push_back(ParamSpec{
      "geometry.bed_surface_mm", "mm",
      "bed-surface height (downbed above, horizontal transport below), or 'auto' (solids fraction)",
      [](P& p, const std::string& v) {
        if (trim(v) == "auto") {
          p.geometry.bed_surface_auto = true;
          return;
        }
        p.geometry.bed_surface_auto = false;
        p.geometry.bed_surface = 1e-3 * non_negative("geometry.bed_surface_mm",
                                                     parse_double("geometry.bed_surface_mm", v));
      },
      [](const P& p) {
        return p.geometry.bed_surface_auto ? std::string("auto")
                                           : fmt(1e3 * p.geometry.bed_surface);
      }});
  s.push_back(
      ParamSpec{"geometry.bed_solids_fraction", "",
                "auto bed surface: highest level where the annulus solids fraction reaches this",
                [](P& p, const std::string& v) {
                  const double f = parse_double("geometry.bed_solids_fraction", v);
                  if (!(f > 0.0 && f < 1.0)) {
                    throw InputError("geometry.bed_solids_fraction: must be in (0, 1), got " + v);
                  }
                  p.geometry.bed_solids_fraction = f;
                },
                [](const P& p) { return fmt(p.geometry.bed_solids_fraction); }});
  s.push_back(length_mm("geometry.vessel_bottom_diameter_mm",
                        "D_c, vessel diameter at the distributor (auto bed surface)", &P::geometry,
                        &GeometryParams::vessel_bottom_diameter, false));
  s.push_back(length_mm("geometry.vessel_top_diameter_mm",
                        "D_e, vessel diameter above the cone (auto bed surface)", &P::geometry,
                        &GeometryParams::vessel_top_diameter, false));
  s.push_back(length_mm("geometry.cone_height_mm",
                        "H_c, height of the conical part (auto bed surface)", &P::geometry,
                        &GeometryParams::cone_height, false));
  s.push_back(length_mm("detection.hysteresis_mm",
                        "a region counts as left only when the centre is this far outside it",
                        &P::detection, &DetectionParams::hysteresis, true));
  s.push_back(seconds("detection.min_dwell_s",
                      "a newly entered region must be held this long to count as a visit",
                      &P::detection, &DetectionParams::min_dwell));
  s.push_back(seconds("detection.max_gap_s",
                      "a particle missing from the data longer than this starts afresh",
                      &P::detection, &DetectionParams::max_gap));
  s.push_back(ParamSpec{
      "statistics.bootstrap_samples", "", "bootstrap replicates per confidence interval (0: none)",
      [](P& p, const std::string& v) {
        const long long n = parse_int("statistics.bootstrap_samples", v);
        if (n < 0 || n > 1000000) {
          throw InputError("statistics.bootstrap_samples: must be in [0, 1000000], got " + v);
        }
        p.statistics.bootstrap_samples = static_cast<int>(n);
      },
      [](const P& p) { return std::to_string(p.statistics.bootstrap_samples); }});
  s.push_back(ParamSpec{"statistics.seed", "",
                        "bootstrap random seed (fixed, so reports are reproducible)",
                        [](P& p, const std::string& v) {
                          const long long n = parse_int("statistics.seed", v);
                          if (n < 0) {
                            throw InputError("statistics.seed: must be >= 0, got " + v);
                          }
                          p.statistics.seed = static_cast<unsigned long long>(n);
                        },
                        [](const P& p) { return std::to_string(p.statistics.seed); }});
  s.push_back(ParamSpec{"statistics.confidence", "", "confidence level of the bootstrap intervals",
                        [](P& p, const std::string& v) {
                          const double c = parse_double("statistics.confidence", v);
                          if (!(c > 0.0 && c < 1.0)) {
                            throw InputError("statistics.confidence: must be in (0, 1), got " + v);
                          }
                          p.statistics.confidence = c;
                        },
                        [](const P& p) { return fmt(p.statistics.confidence); }});
  s.push_back(ParamSpec{"statistics.histogram_bins", "", "bins of every histogram",
                        [](P& p, const std::string& v) {
                          const long long n = parse_int("statistics.histogram_bins", v);
                          if (n < 1 || n > 10000) {
                            throw InputError(
                                "statistics.histogram_bins: must be in [1, 10000], got " + v);
                          }
                          p.statistics.histogram_bins = static_cast<int>(n);
                        },
                        [](const P& p) { return std::to_string(p.statistics.histogram_bins); }});
  s.push_back(ParamSpec{
      "statistics.size_class_edges_mm", "mm",
      "diameters separating size classes, ascending ([]: split at the largest gap > 10 %)",
      [](P& p, const std::string& v) {
        std::vector<double> edges;
        for (const auto& item : split_list(v)) {
          edges.push_back(1e-3 * positive("statistics.size_class_edges_mm",
                                          parse_double("statistics.size_class_edges_mm", item)));
          if (edges.size() > 1 && !(edges.back() > edges[edges.size() - 2])) {
            throw InputError("statistics.size_class_edges_mm: must be ascending, got '" + v + "'");
          }
        }
        p.statistics.size_class_edges = edges;
      },
      [](const P& p) {
        std::string out = "[";
        for (std::size_t i = 0; i < p.statistics.size_class_edges.size(); ++i) {
          out += (i ? ", " : "") + fmt(1e3 * p.statistics.size_class_edges[i]);
        }
        return out + "]";
      }});
  s.push_back(ParamSpec{
      "steady.start_s", "s",
      "start of the steady window (cycles, residence, Little, Kaplan-Meier): auto (MSER-5 on "
      "the tube entry rate) or a time",
      [](P& p, const std::string& v) {
        if (trim(v) == "auto") {
          p.steady.start_auto = true;
          return;
        }
        p.steady.start = non_negative("steady.start_s", parse_double("steady.start_s", v));
        p.steady.start_auto = false;
      },
      [](const P& p) { return p.steady.start_auto ? std::string("auto") : fmt(p.steady.start); }});
  s.push_back(ParamSpec{"steady.bin_s", "s",
                        "bin of the tube-entry-rate series the steady-state test reads",
                        [](P& p, const std::string& v) {
                          p.steady.bin = positive("steady.bin_s", parse_double("steady.bin_s", v));
                        },
                        [](const P& p) { return fmt(p.steady.bin); }});
  s.push_back(ParamSpec{"steady.batches", "",
                        "batches of the batch-means intervals (Little's law), 2 to 1000",
                        [](P& p, const std::string& v) {
                          const long long n = parse_int("steady.batches", v);
                          if (n < 2 || n > 1000) {
                            throw InputError("steady.batches: must be in [2, 1000], got " + v);
                          }
                          p.steady.batches = static_cast<int>(n);
                        },
                        [](const P& p) { return std::to_string(p.steady.batches); }});
  s.push_back(ParamSpec{
      "pept.delimiter", "", "field separator: auto, ',', ';', tab or space (runs of blanks)",
      [](P& p, const std::string& v) {
        const std::string t = v == " " ? "space" : (v == "\t" ? "tab" : trim(v));
        if (t != "auto" && t != "," && t != ";" && t != "tab" && t != "space") {
          throw InputError("pept.delimiter: '" + v + "' is not one of auto, ',', ';', tab, space");
        }
        p.pept.delimiter = t;
      },
      [](const P& p) { return p.pept.delimiter; }});
  s.push_back(ParamSpec{
      "pept.columns", "", "0-based fields of t, x, y, z, error (error -1: the file has none)",
      [](P& p, const std::string& v) {
        const auto items = split_list(v);
        if (items.size() != 5 && items.size() != 4) {
          throw InputError("pept.columns: needs 4 or 5 values (t, x, y, z[, error]), got '" + v +
                           "'");
        }
        std::array<int, 5> c{0, 0, 0, 0, -1};
        for (std::size_t i = 0; i < items.size(); ++i) {
          const long long n = parse_int("pept.columns", items[i]);
          if (n < (i == 4 ? -1 : 0) || n > 1000) {
            throw InputError("pept.columns: bad field index '" + items[i] + "'");
          }
          c[i] = static_cast<int>(n);
        }
        p.pept.columns = c;
        p.pept.columns_given = true;
      },
      [](const P& p) {
        std::string out = "[";
        for (std::size_t i = 0; i < 5; ++i) {
          out += (i ? ", " : "") + std::to_string(p.pept.columns[i]);
        }
        return out + "]";
      }});
  s.push_back(ParamSpec{
      "pept.label_column", "",
      "0-based field of the tracer label (several tracers in one file, as the pept library "
      "writes them); -1: the header's 'label' column if there is one, else one tracer",
      [](P& p, const std::string& v) {
        const long long n = parse_int("pept.label_column", v);
        if (n < -1 || n > 1000) {
          throw InputError("pept.label_column: '" + v + "' must be -1 or a field index 0-1000");
        }
        p.pept.label_column = static_cast<int>(n);
      },
      [](const P& p) { return std::to_string(p.pept.label_column); }});
  s.push_back(ParamSpec{
      "pept.time_unit", "", "unit of the time column: s, ms, us",
      [](P& p, const std::string& v) { p.pept.time_unit = time_unit("pept.time_unit", v); },
      [](const P& p) { return time_unit_name(p.pept.time_unit); }});
  s.push_back(ParamSpec{
      "pept.length_unit", "", "unit of x, y, z, error and origin: m, cm, mm, um",
      [](P& p, const std::string& v) { p.pept.length_unit = length_unit("pept.length_unit", v); },
      [](const P& p) { return length_unit_name(p.pept.length_unit); }});
  s.push_back(ParamSpec{
      "pept.axes", "",
      "file axis giving vessel x, y, z (vertical): e.g. [x, -z, y] when the file's y is up",
      [](P& p, const std::string& v) {
        const auto items = split_list(v);
        if (items.size() != 3) {
          throw InputError("pept.axes: needs 3 entries like [x, y, z], got '" + v + "'");
        }
        std::array<int, 3> a{};
        int used = 0;
        for (std::size_t i = 0; i < 3; ++i) {
          std::string t = items[i];
          int sign = 1;
          if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
            sign = t[0] == '-' ? -1 : 1;
            t = t.substr(1);
          }
          int axis = 0;
          if (t == "x") {
            axis = 1;
          }
          if (t == "y") {
            axis = 2;
          }
          if (t == "z") {
            axis = 3;
          }
          if (axis == 0) {
            throw InputError("pept.axes: '" + items[i] + "' is not one of x, y, z, -x, -y, -z");
          }
          if (used & (1 << axis)) {
            std::string msg = "pept.axes: axis '" + t;
            msg += "' used twice in '" + v + "'";
            throw InputError(msg);
          }
          used |= 1 << axis;
          a[i] = sign * axis;
        }
        p.pept.axes = a;
      },
      [](const P& p) {
        std::string out = "[";
        for (std::size_t i = 0; i < 3; ++i) {
          const int a = p.pept.axes[i];
          out += std::string(i ? ", " : "") + (a < 0 ? "-" : "") + "xyz"[std::abs(a) - 1];
        }
        return out + "]";
      }});
  s.push_back(ParamSpec{"pept.origin", "file length unit",
                        "file coordinates of the vessel origin (axis on the distributor plate)",
                        [](P& p, const std::string& v) {
                          const auto items = split_list(v);
                          if (items.size() != 3) {
                            throw InputError("pept.origin: needs 3 values, got '" + v + "'");
                          }
                          for (std::size_t i = 0; i < 3; ++i) {
                            p.pept.origin[i] = parse_double("pept.origin", items[i]);
                          }
                        },
                        [](const P& p) {
                          return "[" + fmt(p.pept.origin[0]) + ", " + fmt(p.pept.origin[1]) + ", " +
                                 fmt(p.pept.origin[2]) + "]";
                        }});
  s.push_back(length_mm("pept.max_error_mm", "drop locations whose error is larger (0: keep all)",
                        &P::pept, &PeptParams::max_error, true));
  s.push_back(seconds("pept.resample_s", "resample the track to this fixed interval (0: as read)",
                      &P::pept, &PeptParams::resample));
  s.push_back(length_mm("pept.tracer_diameter_mm", "tracer diameter (its size class)", &P::pept,
                        &PeptParams::diameter, false));
  s.push_back(
      ParamSpec{"liggghts.timestep_s", "s", "DEM time step of LIGGGHTS dumps (time = step * this)",
                [](P& p, const std::string& v) {
                  p.liggghts.timestep =
                      positive("liggghts.timestep_s", parse_double("liggghts.timestep_s", v));
                },
                [](const P& p) { return fmt(p.liggghts.timestep); }});
  s.push_back(ParamSpec{"liggghts.length_unit", "", "unit of dump positions: m, cm, mm, um",
                        [](P& p, const std::string& v) {
                          p.liggghts.length_unit = length_unit("liggghts.length_unit", v);
                        },
                        [](const P& p) { return length_unit_name(p.liggghts.length_unit); }});
  s.push_back(length_mm("field.bin_mm", "bin size of the velocity map in r and z", &P::field,
                        &FieldParams::bin, false));
  s.push_back(length_mm("field.r_max_mm", "outer radius of the velocity map", &P::field,
                        &FieldParams::r_max, false));
  s.push_back(length_mm("field.z_max_mm", "top of the velocity map", &P::field, &FieldParams::z_max,
                        false));
  s.push_back(ParamSpec{"locator.events_per_slice", "", "lines of response per tracer location",
                        [](P& p, const std::string& v) {
                          const long long n = parse_int("locator.events_per_slice", v);
                          if (n < 3 || n > 10000000) {
                            throw InputError("locator.events_per_slice: must be in [3, 1e7], got " +
                                             v);
                          }
                          p.locator.events_per_slice = static_cast<int>(n);
                        },
                        [](const P& p) { return std::to_string(p.locator.events_per_slice); }});
  s.push_back(ParamSpec{"locator.f_opt", "",
                        "fraction of the slice's lines kept in the final location",
                        [](P& p, const std::string& v) {
                          const double f = parse_double("locator.f_opt", v);
                          if (!(f > 0.0 && f <= 1.0)) {
                            throw InputError("locator.f_opt: must be in (0, 1], got " + v);
                          }
                          p.locator.f_opt = f;
                        },
                        [](const P& p) { return fmt(p.locator.f_opt); }});
  s.push_back(ParamSpec{"locator.iterations", "",
                        "iterations that discard the farthest lines down to f_opt",
                        [](P& p, const std::string& v) {
                          const long long n = parse_int("locator.iterations", v);
                          if (n < 1 || n > 100) {
                            throw InputError("locator.iterations: must be in [1, 100], got " + v);
                          }
                          p.locator.iterations = static_cast<int>(n);
                        },
                        [](const P& p) { return std::to_string(p.locator.iterations); }});
  s.push_back(ParamSpec{
      "locator.time_unit", "", "unit of the LOR time column: s, ms, us",
      [](P& p, const std::string& v) { p.locator.time_unit = time_unit("locator.time_unit", v); },
      [](const P& p) { return time_unit_name(p.locator.time_unit); }});
  s.push_back(ParamSpec{"locator.length_unit", "", "unit of the LOR end points: m, cm, mm, um",
                        [](P& p, const std::string& v) {
                          p.locator.length_unit = length_unit("locator.length_unit", v);
                        },
                        [](const P& p) { return length_unit_name(p.locator.length_unit); }});
  s.push_back(
      ParamSpec{"report.write_visits", "", "also write visits.csv and spray_passes.csv (large)",
                [](P& p, const std::string& v) {
                  p.report.write_visits = parse_bool("report.write_visits", v);
                },
                [](const P& p) { return std::string(p.report.write_visits ? "true" : "false"); }});
  s.push_back(
      ParamSpec{"report.write_cycles", "", "write cycles.csv, one row per cycle",
                [](P& p, const std::string& v) {
                  p.report.write_cycles = parse_bool("report.write_cycles", v);
                },
                [](const P& p) { return std::string(p.report.write_cycles ? "true" : "false"); }});
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) {
    row[j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

const ParamSpec& find_spec(const std::string& key) {
  for (const auto& s : param_specs()) {
    if (s.key == key) {
      return s;
    }
  }
  // A near miss (up to 3 edits, e.g. a missing "_mm") is named first.
  std::string best;
  std::size_t best_d = 4;
  for (const auto& s : param_specs()) {
    const std::size_t d = edit_distance(key, s.key);
    if (d < best_d) {
      best_d = d;
      best = s.key;
    }
  }
  if (!best.empty()) {
    throw InputError("unknown parameter '" + key + "' (did you mean '" + best + "'?)");
  }
  std::string valid;
  for (const auto& s : param_specs()) {
    valid += (valid.empty() ? "" : ", ") + s.key;
  }
  throw InputError("unknown parameter '" + key + "'; valid: " + valid);
}

void apply_node(AnalysisParams& params, const YAML::Node& node, const std::string& prefix,
                const std::string& path) {
  for (const auto& kv : node) {
    const std::string key = prefix + kv.first.as<std::string>();
    const std::string where = path + ":" + std::to_string(kv.first.Mark().line + 1) + ": ";
    const YAML::Node& value = kv.second;
    try {
      if (value.IsMap()) {
        apply_node(params, value, key + ".", path);
        continue;
      }
      std::string text;
      if (value.IsSequence()) {
        for (const auto& item : value) {
          if (!item.IsScalar()) {
            throw InputError(key + ": list items must be scalars");
          }
          if (!text.empty()) {
            text += ",";
          }
          text += item.as<std::string>();
        }
        text = "[" + text + "]";
      } else if (value.IsScalar()) {
        text = value.as<std::string>();
      } else {
        throw InputError(key + ": has no value");
      }
      find_spec(key).set(params, text);
    } catch (const InputError& e) {
      throw InputError(where + e.what());
    }
  }
}

}  // namespace

const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs = build_specs();
  return specs;
}

void apply_setting(AnalysisParams& params, const std::string& key_equals_value) {
  const auto eq = key_equals_value.find('=');
  if (eq == std::string::npos) {
    throw InputError("--set '" + key_equals_value + "': expected key=value");
  }
  find_spec(trim(key_equals_value.substr(0, eq))).set(params, key_equals_value.substr(eq + 1));
}

namespace {

// Parses a YAML file; an unreadable file is named as `what`, a syntax error by its line.
YAML::Node load_yaml(const std::string& path, const std::string& what) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open " + what);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace

void apply_yaml_file(AnalysisParams& params, const std::string& path) {
  const YAML::Node root = load_yaml(path, "the parameter file");
  if (root.IsNull()) {
    return;
  }
  if (!root.IsMap()) {
    throw InputError(path + ": the parameter file must be a map of sections");
  }
  apply_node(params, root, "", path);
}

namespace {

// A number of the resolved configuration at `node`; `key` names it in errors.
double run_number(const YAML::Node& node, const std::string& path, const std::string& key) {
  try {
    const double x = node.as<double>();
    if (!std::isfinite(x)) throw YAML::Exception(node.Mark(), "not finite");
    return x;
  } catch (const YAML::Exception&) {
    throw InputError(path + ": " + key + ": '" + node.Scalar() + "' is not a number");
  }
}

std::array<double, 3> run_triple(const YAML::Node& node, const std::string& path,
                                 const std::string& key) {
  if (!node.IsSequence() || node.size() != 3) {
    throw InputError(path + ": " + key + ": expected 3 numbers [x, y, z]");
  }
  std::array<double, 3> v{};
  for (std::size_t i = 0; i < 3; ++i) v[i] = run_number(node[i], path, key);
  return v;
}

// The spray cone of a run: geometry.spray_cone.* (the one set of keys, read by the drying
// node too). Run folders written before those keys existed had two cones: the drying
// node's (drying.spray.nozzle, axis, cone_height, cone_half_angle; listed only when the
// film model ran) and the regions' (geometry.VESSEL.spray_height, spray_half_angle, nozzle
// taken from drying.spray.nozzle). The drying node's is where the spray went, so it is
// used when present, and the note says where the two differed. Returns that note ("" when
// nothing to say).
std::string run_spray_cone(GeometryParams& g, const YAML::Node& root, const std::string& path,
                           const std::string& vessel) {
  const YAML::Node cone = root["geometry"]["spray_cone"];
  if (cone && cone.IsMap()) {
    auto need = [&](const char* key) {
      const YAML::Node n = cone[key];
      if (!n) {
        throw InputError(path + ": geometry.spray_cone." + key +
                         ": missing (a resolved configuration lists every key)");
      }
      return n;
    };
    g.nozzle = run_triple(need("nozzle"), path, "geometry.spray_cone.nozzle");
    g.spray_axis = run_triple(need("axis"), path, "geometry.spray_cone.axis");
    g.spray_height = run_number(need("height"), path, "geometry.spray_cone.height");
    g.spray_half_angle = run_number(need("half_angle"), path, "geometry.spray_cone.half_angle") *
                         std::numbers::pi / 180.0;
    return "";
  }
  // An older run folder.
  const std::string pre = "geometry." + vessel + ".";
  const YAML::Node v = root["geometry"][vessel];
  for (const char* key : {"spray_height", "spray_half_angle"}) {
    if (!v[key]) {
      throw InputError(path + ": neither geometry.spray_cone nor " + pre + key +
                       " (older runs) is listed: not a resolved configuration of `wurster run`");
    }
  }
  g.spray_height = run_number(v["spray_height"], path, pre + "spray_height");
  g.spray_half_angle =
      run_number(v["spray_half_angle"], path, pre + "spray_half_angle") * std::numbers::pi / 180.0;
  const YAML::Node drying = root["drying"];
  const YAML::Node spray = drying ? drying["spray"] : YAML::Node();
  if (!drying || !drying["enabled"] || drying["enabled"].as<std::string>() != "true" || !spray ||
      !spray.IsMap() || !spray["nozzle"]) {
    return "";
  }
  g.nozzle = run_triple(spray["nozzle"], path, "drying.spray.nozzle");
  std::string differs;
  // key: the drying node's; to_si: its unit to m or rad; shown: the unit of the note.
  auto take = [&](const char* key, double* field, double to_si, double shown, const char* unit,
                  const std::string& old_key) {
    if (!spray[key]) return;
    const double x = run_number(spray[key], path, std::string("drying.spray.") + key) * to_si;
    if (x != *field) {
      differs += ", " + old_key + " " + fmt(*field * shown) + " -> " + fmt(x * shown) + " " + unit;
    }
    *field = x;
  };
  take("cone_height", &g.spray_height, 1.0, 1e3, "mm", pre + "spray_height");
  take("cone_half_angle", &g.spray_half_angle, std::numbers::pi / 180.0, 180.0 / std::numbers::pi,
       "deg", pre + "spray_half_angle");
  if (spray["axis"]) {
    const auto axis = run_triple(spray["axis"], path, "drying.spray.axis");
    if (axis != g.spray_axis) differs += ", axis from drying.spray.axis";
    g.spray_axis = axis;
  }
  if (differs.empty()) return "";
  return " (an older run: the spray cone is the drying node's, drying.spray.*; the regions' "
         "keys differed" +
         differs + ")";
}

}  // namespace

std::string apply_run_geometry(AnalysisParams& params, const std::string& path) {
  const YAML::Node root = load_yaml(path, "the run's resolved configuration");
  const YAML::Node geometry = root["geometry"];
  if (!geometry || !geometry.IsMap() || !geometry["vessel"]) return "";
  const std::string vessel = geometry["vessel"].as<std::string>();
  if (vessel != "strea1" && vessel != "lab_cc") return "";
  const YAML::Node v = geometry[vessel];
  if (!v || !v.IsMap()) {
    throw InputError(path + ": geometry." + vessel +
                     ": missing (a resolved configuration lists every key)");
  }
  auto length = [&](const char* key) {
    const YAML::Node n = v[key];
    if (!n) {
      throw InputError(path + ": geometry." + vessel + "." + key +
                       ": missing (a resolved configuration lists every key)");
    }
    try {
      const double x = n.as<double>();
      if (!(x >= 0.0) || !std::isfinite(x)) throw YAML::Exception(n.Mark(), "negative");
      return x;
    } catch (const YAML::Exception&) {
      throw InputError(path + ": geometry." + vessel + "." + key + ": '" + n.Scalar() +
                       "' is not a length >= 0 in m");
    }
  };
  auto& g = params.geometry;
  g.tube_diameter = length("d_t");
  g.gap = length("h_p");
  g.tube_length = length("h_t");
  g.vessel_bottom_diameter = length("d_c");
  g.vessel_top_diameter = length("d_e");
  g.cone_height = length("h_c");
  g.bed_surface_auto = true;
  const std::string cone_note = run_spray_cone(g, root, path, vessel);
  std::ostringstream note;
  note << "vessel from " << path << ": " << vessel << ", tube " << 1e3 * g.tube_diameter << " mm x "
       << 1e3 * g.tube_length << " mm at a " << 1e3 * g.gap << " mm gap, spray cone "
       << 1e3 * g.spray_height << " mm" << cone_note;
  return note.str();
}

void write_param_reference(std::ostream& out) {
  const AnalysisParams defaults;
  out << "| key | unit | default | doc |\n|---|---|---|---|\n";
  for (const auto& s : param_specs()) {
    out << "| `" << s.key << "` | " << s.unit << " | `" << s.get(defaults) << "` | " << s.doc
        << " |\n";
  }
}

void validate(const AnalysisParams& p) {
  const auto& g = p.geometry;
  if (g.spray_height > g.gap + g.tube_length) {
    throw InputError("geometry.spray_height_mm: the spray cone (" + fmt(1e3 * g.spray_height) +
                     " mm) reaches above the tube top (" + fmt(1e3 * (g.gap + g.tube_length)) +
                     " mm)");
  }
  if (p.detection.max_gap <= 0.0) {
    throw InputError("detection.max_gap_s: must be > 0");
  }
  if (p.field.bin > p.field.r_max || p.field.bin > p.field.z_max) {
    throw InputError("field.bin_mm: larger than the map (field.r_max_mm, field.z_max_mm)");
  }
}

}  // namespace wurster::analysis
