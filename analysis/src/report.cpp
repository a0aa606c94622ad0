#include "wurster/analysis/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "svg.hpp"
#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::string num(double v, int digits = 6) {
  if (!std::isfinite(v)) {
    return "nan";
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string json_num(double v) { return std::isfinite(v) ? num(v, 10) : "null"; }

std::string json_str(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::ofstream open_out(const std::string& path) {
  std::ofstream out(path);
  if (!out) {
    throw InputError(path + ": cannot write");
  }
  out.precision(10);
  return out;
}

struct Values {
  std::vector<double> v;
  std::vector<std::uint32_t> c;
  void add(double value, std::uint32_t cluster) {
    v.push_back(value);
    c.push_back(cluster);
  }
};

double max_of(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) {
    m = std::max(m, x);
  }
  return m;
}

// The quantities of a class, in report order: name, unit, (all, ideal) values.
struct Gathered {
  std::vector<std::string> names;
  std::vector<std::string> units;
  std::vector<Values> all;
  std::vector<Values> ideal;
  std::vector<bool> has_ideal;
};

// Cycles starting before t0 (the steady window's start), their visits, and passes entered
// before t0 are left out.
Gathered gather(const AnalysisResult& r, const SizeClasses& sc, int cls, double t0) {
  Gathered g;
  auto add_quantity = [&](const std::string& name, const std::string& unit, bool ideal) {
    g.names.push_back(name);
    g.units.push_back(unit);
    g.all.emplace_back();
    g.ideal.emplace_back();
    g.has_ideal.push_back(ideal);
  };
  add_quantity("cycle_time", "s", true);
  add_quantity("tube_fraction", "", true);
  add_quantity("recirculations_per_cycle", "", false);
  add_quantity("spray_time_per_cycle", "s", true);
  add_quantity("spray_passes_per_cycle", "", true);
  for (int k = 0; k < kRegionCount; ++k) {
    add_quantity("residence_" + std::string(region_name(static_cast<Region>(k))), "s", true);
  }
  add_quantity("spray_residence", "s", true);
  add_quantity("entrance_distance", "m", true);
  const bool clustered = r.particles.size() > 1;
  auto in_class = [&](std::uint32_t p) { return cls < 0 || sc.of_particle[p] == cls; };
  for (std::size_t i = 0; i < r.cycles.size(); ++i) {
    const Cycle& c = r.cycles[i];
    if (!in_class(c.particle) || c.t_start < t0) {
      continue;
    }
    const std::uint32_t cl = clustered ? c.particle : static_cast<std::uint32_t>(i);
    const double q[5] = {c.duration(), c.region_time[0] / c.duration(),
                         static_cast<double>(c.recirculations), c.spray_time,
                         static_cast<double>(c.spray_passes)};
    for (std::size_t k = 0; k < 5; ++k) {
      g.all[k].add(q[k], cl);
      if (c.ideal()) {
        g.ideal[k].add(q[k], cl);
      }
    }
  }
  for (const Visit& v : r.visits) {
    if (!in_class(v.particle) || r.cycles[v.cycle].t_start < t0) {
      continue;
    }
    const std::size_t k = 5 + static_cast<std::size_t>(v.region);
    const std::uint32_t cl = clustered ? v.particle : v.cycle;
    g.all[k].add(v.duration, cl);
    if (r.cycles[v.cycle].ideal()) {
      g.ideal[k].add(v.duration, cl);
    }
  }
  for (std::size_t i = 0; i < r.passes.size(); ++i) {
    const SprayPass& p = r.passes[i];
    if (!in_class(p.particle) || p.t_in < t0 ||
        (p.cycle >= 0 && r.cycles[static_cast<std::size_t>(p.cycle)].t_start < t0)) {
      continue;
    }
    const std::uint32_t cl = clustered
                                 ? p.particle
                                 : (p.cycle >= 0 ? static_cast<std::uint32_t>(p.cycle)
                                                 : static_cast<std::uint32_t>(r.cycles.size() + i));
    const bool ideal = p.cycle >= 0 && r.cycles[static_cast<std::size_t>(p.cycle)].ideal();
    g.all[9].add(p.duration, cl);
    g.all[10].add(p.entrance_distance, cl);
    if (ideal) {
      g.ideal[9].add(p.duration, cl);
      g.ideal[10].add(p.entrance_distance, cl);
    }
  }
  return g;
}

struct Series {
  const Histogram* h;
  const char* colour;
  bool dashed;
  std::string label;
};

// Step lines of histograms as probability density (1 / unit), x scaled by xscale.
void plot_histograms(svg::Canvas& c, svg::Axes ax, const std::vector<Series>& series, double xscale,
                     const std::string& xlabel, const std::string& title) {
  double ymax = 0.0;
  double xmax = 0.0;
  for (const auto& s : series) {
    const double tot = static_cast<double>(s.h->total() + s.h->under + s.h->over);
    if (tot <= 0) {
      continue;
    }
    for (auto n : s.h->counts) {
      ymax = std::max(ymax, static_cast<double>(n) / (tot * s.h->width() * xscale));
    }
    xmax = std::max(xmax, s.h->hi * xscale);
  }
  ax.xmin = 0.0;
  ax.xmax = xmax > 0.0 ? xmax : 1.0;
  ax.ymin = 0.0;
  ax.ymax = ymax > 0.0 ? 1.05 * ymax : 1.0;
  ax.draw(c, xlabel, "probability density", title);
  double ly = ax.top + 14;
  for (const auto& s : series) {
    const double tot = static_cast<double>(s.h->total() + s.h->under + s.h->over);
    if (tot <= 0) {
      continue;
    }
    std::vector<double> pts{ax.px(s.h->lo * xscale), ax.py(0.0)};
    for (std::size_t i = 0; i < s.h->counts.size(); ++i) {
      const double y = static_cast<double>(s.h->counts[i]) / (tot * s.h->width() * xscale);
      const double x0 = (s.h->lo + static_cast<double>(i) * s.h->width()) * xscale;
      pts.insert(pts.end(), {ax.px(x0), ax.py(y), ax.px(x0 + s.h->width() * xscale), ax.py(y)});
    }
    pts.insert(pts.end(), {ax.px(s.h->hi * xscale), ax.py(0.0)});
    c.polyline(pts, s.colour, s.dashed ? 1.2 : 1.8, s.dashed ? "4,3" : nullptr);
    c.line(ax.left + ax.width - 230, ly - 4, ax.left + ax.width - 210, ly - 4, s.colour, 2.0,
           s.dashed ? "4,3" : nullptr);
    c.text(ax.left + ax.width - 205, ly, s.label, 10);
    ly += 14;
  }
}

void write_velocity_svg(const VelocityField& f, const AnalysisParams& p, double bed,
                        const std::string& path) {
  const double r_max = f.bin * f.nr;
  const double z_max = f.bin * f.nz;
  const double scale_px = std::min(560.0 / (2.0 * r_max), 560.0 / z_max);
  svg::Canvas c(2.0 * r_max * scale_px + 140, z_max * scale_px + 110);
  svg::Axes ax{70,  40,         2.0 * r_max * scale_px, z_max * scale_px, -1e3 * r_max, 1e3 * r_max,
               0.0, 1e3 * z_max};
  double vmax = 0.0;
  for (std::size_t i = 0; i < f.count.size(); ++i) {
    if (f.count[i] > 0) {
      vmax = std::max(vmax, std::hypot(f.sum_vr[i], f.sum_vz[i]) / f.count[i]);
    }
  }
  if (vmax <= 0.0) {
    vmax = 1.0;
  }
  const double cell = f.bin * scale_px;
  for (int iz = 0; iz < f.nz; ++iz) {
    for (int ir = 0; ir < f.nr; ++ir) {
      const auto i = static_cast<std::size_t>(iz) * static_cast<std::size_t>(f.nr) +
                     static_cast<std::size_t>(ir);
      if (f.count[i] <= 0) {
        continue;
      }
      const double vr = f.sum_vr[i] / f.count[i];
      const double vz = f.sum_vz[i] / f.count[i];
      const double s = std::hypot(vr, vz) / vmax;
      // White (slow) to dark blue (fast).
      char fill[16];
      std::snprintf(fill, sizeof fill, "#%02x%02x%02x", static_cast<int>(255 - 215 * s),
                    static_cast<int>(255 - 175 * s), static_cast<int>(255 - 75 * s));
      const double zc = (iz + 0.5) * f.bin;
      for (int side : {-1, 1}) {
        const double rc = side * (ir + 0.5) * f.bin;
        const double x = ax.px(1e3 * rc) - 0.5 * cell;
        const double y = ax.py(1e3 * zc) - 0.5 * cell;
        c.rect(x, y, cell, cell, fill);
        // Length grows with speed, but never below 30 % of a cell so every direction shows.
        const double len = 0.9 * cell * (0.3 + 0.7 * std::hypot(vr, vz) / vmax);
        const double norm = std::hypot(vr, vz);
        if (norm > 0.0 && f.count[i] >= 3) {
          const double ux = side * vr / norm;
          const double uz = vz / norm;
          const double cx = ax.px(1e3 * rc);
          const double cy = ax.py(1e3 * zc);
          c.arrow(cx - 0.5 * len * ux, cy + 0.5 * len * uz, cx + 0.5 * len * ux,
                  cy - 0.5 * len * uz, "#222", 0.6);
        }
      }
    }
  }
  const auto& g = p.geometry;
  const double rt = 1e3 * 0.5 * g.tube_diameter;
  for (double side : {-1.0, 1.0}) {
    c.line(ax.px(side * rt), ax.py(1e3 * g.gap), ax.px(side * rt),
           ax.py(1e3 * (g.gap + g.tube_length)), "#d62728", 2.0);
    const double zc = 1e3 * (g.nozzle[2] + g.spray_height);
    c.line(ax.px(1e3 * g.nozzle[0]), ax.py(1e3 * g.nozzle[2]),
           ax.px(1e3 * g.nozzle[0] + side * 1e3 * g.spray_height * std::tan(g.spray_half_angle)),
           ax.py(zc), "#ff7f0e", 1.2, "4,3");
  }
  c.line(ax.px(-1e3 * g.nozzle[0] - 1e3 * g.spray_height * std::tan(g.spray_half_angle)),
         ax.py(1e3 * (g.nozzle[2] + g.spray_height)),
         ax.px(1e3 * g.nozzle[0] + 1e3 * g.spray_height * std::tan(g.spray_half_angle)),
         ax.py(1e3 * (g.nozzle[2] + g.spray_height)), "#ff7f0e", 1.2, "4,3");
  c.line(ax.left, ax.py(1e3 * bed), ax.left + ax.width, ax.py(1e3 * bed), "#2ca02c", 1.0, "6,3");
  ax.draw(c, "r (mm), mirrored about the axis", "z (mm)",
          "particle velocity, azimuthal average (max " + num(vmax, 3) + " m/s)");
  c.text(ax.left + ax.width + 6, ax.py(1e3 * bed) + 4, "bed", 10, "start", 0.0, "#2ca02c");
  c.save(path);
}

}  // namespace

const QuantityStats* ClassReport::find(const std::string& quantity, const std::string& set) const {
  for (const auto& s : stats) {
    if (s.quantity == quantity && s.set == set) {
      return &s;
    }
  }
  return nullptr;
}

SizeClasses assign_size_classes(const std::vector<ParticleInfo>& particles,
                                const std::vector<double>& edges_in) {
  SizeClasses sc;
  std::vector<double> edges = edges_in;
  if (edges.empty() && !particles.empty()) {
    std::vector<double> d;
    d.reserve(particles.size());
    for (const auto& p : particles) {
      d.push_back(p.diameter);
    }
    std::sort(d.begin(), d.end());
    double best_ratio = 1.10;  // a gap above 10 % separates nominal sizes (see header)
    double split = 0.0;
    for (std::size_t i = 1; i < d.size(); ++i) {
      if (d[i - 1] > 0.0 && d[i] / d[i - 1] > best_ratio) {
        best_ratio = d[i] / d[i - 1];
        split = std::sqrt(d[i] * d[i - 1]);
      }
    }
    if (split > 0.0) {
      edges.push_back(split);
    }
  }
  std::vector<double> bounds{0.0};
  bounds.insert(bounds.end(), edges.begin(), edges.end());
  bounds.push_back(std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    SizeClass c;
    c.lo = bounds[k];
    c.hi = bounds[k + 1];
    c.name = k == 0 && bounds.size() == 2 ? "all"
             : k == 0                     ? "d<" + num(1e3 * c.hi, 4) + "mm"
             : std::isinf(c.hi)           ? "d>=" + num(1e3 * c.lo, 4) + "mm"
                                : "d" + num(1e3 * c.lo, 4) + "-" + num(1e3 * c.hi, 4) + "mm";
    sc.classes.push_back(c);
  }
  for (const auto& p : particles) {
    int k = 0;
    while (k + 1 < static_cast<int>(sc.classes.size()) &&
           p.diameter >= sc.classes[static_cast<std::size_t>(k)].hi) {
      ++k;
    }
    sc.of_particle.push_back(k);
  }
  return sc;
}

void find_steady_start(const AnalysisResult& r, const SteadyParams& params, Report& rep) {
  rep.steady_detected = false;
  rep.steady_batches = 0;
  rep.steady_truncated = 0;
  rep.steady_start = r.t_first;
  if (!params.start_auto) {
    if (params.start > r.t_last) {
      throw InputError("steady.start_s: " + num(params.start) +
                       " s is after the end of the data (" + num(r.t_last) +
                       " s); give a time inside it or 'auto'");
    }
    rep.steady_start = std::max(params.start, r.t_first);
    return;
  }
  const auto bins = static_cast<std::size_t>(std::floor((r.t_last - r.t_first) / params.bin));
  if (bins / 5 < kMinSteadyBatches) {
    return;  // too short for the test: the whole data set
  }
  std::vector<double> edges(bins + 1);
  for (std::size_t j = 0; j <= bins; ++j) {
    edges[j] = r.t_first + static_cast<double>(j) * params.bin;
  }
  const FlowSeries f = flow_series(r, std::move(edges));
  rep.steady_batches = bins / 5;
  rep.steady_truncated = mser_truncation(f.tube_entries_below, 5);
  rep.steady_start = r.t_first + static_cast<double>(5 * rep.steady_truncated) * params.bin;
  rep.steady_detected = true;
}

namespace {

QuantityStats estimate_row(const std::string& quantity, const std::string& unit) {
  QuantityStats q;
  q.quantity = quantity;
  q.set = "all";
  q.unit = unit;
  Summary& s = q.summary;
  s.mean = s.std = s.rsd = s.median = s.min = s.max = kNan;
  s.mean_lo = s.mean_hi = s.std_lo = s.std_hi = s.rsd_lo = s.rsd_hi = kNan;
  return q;
}

QuantityStats little_row(const std::string& quantity, const RatioEstimate& e) {
  QuantityStats q = estimate_row(quantity, "s");
  q.summary.n = static_cast<std::size_t>(e.events);
  q.summary.clusters = e.batches;
  q.summary.mean = e.value;
  q.summary.mean_lo = e.lo;
  q.summary.mean_hi = e.hi;
  return q;
}

// Little's law over the steady window in steady.batches equal batches, and Kaplan-Meier
// over the cycles that start in it (closed: events; open at a gap or the end: censored).
void add_flow_estimates(const AnalysisResult& r, const SizeClasses& sc, int cls,
                        const AnalysisParams& params, const Report& rep, ClassReport& cr) {
  auto in_class = [&](std::uint32_t p) { return cls < 0 || sc.of_particle[p] == cls; };
  const double t0 = rep.steady_start;
  const double t1 = r.t_last;
  const auto b = static_cast<std::size_t>(params.steady.batches);
  const double length = (t1 - t0) / static_cast<double>(b);
  std::array<RatioEstimate, kRegionCount> residence{};
  RatioEstimate cycle;
  if (length > 0.0) {
    std::vector<double> edges(b + 1);
    for (std::size_t j = 0; j <= b; ++j) {
      edges[j] = t0 + static_cast<double>(j) * length;
    }
    edges[b] = t1;
    const FlowSeries f = flow_series(r, std::move(edges), in_class);
    for (std::size_t k = 0; k < kRegionCount; ++k) {
      residence[k] = little_ratio(f.holdup[k], f.entries[k], length, params.statistics.confidence);
    }
    cycle = little_ratio(f.present, f.cycle_starts, length, params.statistics.confidence);
  } else {
    cycle = little_ratio({}, {}, 0.0, params.statistics.confidence);
    residence.fill(cycle);
  }

  std::vector<double> time;
  std::vector<std::uint8_t> event;
  std::vector<char> seen(r.particles.size(), 0);
  std::size_t particles = 0;
  auto add = [&](double t, bool closed, std::uint32_t p) {
    time.push_back(t);
    event.push_back(closed ? 1 : 0);
    if (!seen[p]) {
      seen[p] = 1;
      ++particles;
    }
  };
  for (const Cycle& c : r.cycles) {
    if (in_class(c.particle) && c.t_start >= t0) {
      add(c.duration(), true, c.particle);
    }
  }
  for (const OpenCycle& c : r.open_cycles) {
    if (in_class(c.particle) && c.t_start >= t0) {
      add(c.t_censor - c.t_start, false, c.particle);
    }
  }
  cr.km = kaplan_meier(time, event, params.statistics.confidence);
  QuantityStats km = estimate_row("cycle_time_km", "s");
  km.summary.n = cr.km.n;
  km.summary.clusters = particles;
  km.summary.mean = cr.km.mean;
  km.summary.mean_lo = cr.km.mean_lo;
  km.summary.mean_hi = cr.km.mean_hi;
  km.summary.median = cr.km.median;
  if (!time.empty()) {
    km.summary.min = *std::min_element(time.begin(), time.end());
    km.summary.max = cr.km.tau;
  }
  cr.stats.push_back(std::move(km));
  // S(tau): the estimated share of cycles longer than the longest observation (0 when that
  // one closed). Above 0 the mean above is restricted to tau and a lower bound of the mean
  // (docs/models/analysis.md, Kaplan-Meier); the interval is Greenwood's at tau.
  QuantityStats open = estimate_row("cycle_time_km_open", "1");
  open.summary.n = cr.km.n;
  open.summary.clusters = particles;
  if (!cr.km.curve.empty()) {
    const KmPoint& last = cr.km.curve.back();
    open.summary.mean = last.survival;
    open.summary.mean_lo = last.lo;
    open.summary.mean_hi = last.hi;
  } else if (cr.km.n > 0) {
    open.summary.mean = 1.0;  // no cycle closed: every one is still open
  }
  cr.stats.push_back(std::move(open));
  cr.stats.push_back(little_row("cycle_time_little", cycle));
  for (std::size_t k = 0; k < kRegionCount; ++k) {
    cr.stats.push_back(little_row(
        "residence_" + std::string(region_name(static_cast<Region>(k))) + "_little", residence[k]));
  }
  if (cls < 0) {
    QuantityStats st = estimate_row("steady_start", "s");
    st.summary.n = rep.steady_batches;
    st.summary.clusters = rep.steady_truncated;
    st.summary.mean = rep.steady_start;
    cr.stats.push_back(std::move(st));
  }
}

}  // namespace

Report build_report(const AnalysisResult& r, const AnalysisParams& params, const std::string& label,
                    const std::string& input, const std::string& kind) {
  Report rep;
  rep.label = label;
  rep.input = input;
  rep.kind = kind;
  rep.frames = r.frames;
  rep.samples = r.samples;
  rep.particles = r.particles.size();
  rep.duration = r.t_last - r.t_first;
  rep.bed_surface = r.bed_surface;
  rep.restarts = r.restarts;
  rep.open_cycles_dropped = r.open_cycles_dropped;
  const SizeClasses sc = assign_size_classes(r.particles, params.statistics.size_class_edges);
  const int bins = params.statistics.histogram_bins;
  find_steady_start(r, params.steady, rep);
  const double t0 = rep.steady_start;

  std::vector<int> sets{-1};
  if (sc.classes.size() > 1) {
    for (int k = 0; k < static_cast<int>(sc.classes.size()); ++k) {
      sets.push_back(k);
    }
  }
  std::vector<double> hist_hi;
  for (int cls : sets) {
    const Gathered g = gather(r, sc, cls, t0);
    if (cls < 0) {
      for (const auto& v : g.all) {
        hist_hi.push_back(max_of(v.v));
      }
    }
    ClassReport cr;
    cr.name = cls < 0 ? "all" : sc.classes[static_cast<std::size_t>(cls)].name;
    double dsum = 0.0;
    for (std::size_t p = 0; p < r.particles.size(); ++p) {
      if (cls >= 0 && sc.of_particle[p] != cls) {
        continue;
      }
      ++cr.particles;
      dsum += r.particles[p].diameter;
    }
    cr.diameter_mean = cr.particles ? dsum / static_cast<double>(cr.particles) : kNan;
    cr.cycles = g.all[0].v.size();
    cr.ideal_cycles = g.ideal[0].v.size();
    // One paired bootstrap over every quantity and set of the class.
    std::vector<std::span<const double>> vs;
    std::vector<std::span<const std::uint32_t>> cs;
    for (std::size_t q = 0; q < g.names.size(); ++q) {
      for (int set = 0; set < (g.has_ideal[q] ? 2 : 1); ++set) {
        const Values& v = set == 0 ? g.all[q] : g.ideal[q];
        vs.emplace_back(v.v);
        cs.emplace_back(v.c);
      }
    }
    const auto summaries = summarize_paired(vs, cs, params.statistics);
    std::size_t si = 0;
    for (std::size_t q = 0; q < g.names.size(); ++q) {
      for (int set = 0; set < (g.has_ideal[q] ? 2 : 1); ++set) {
        QuantityStats qs;
        qs.quantity = g.names[q];
        qs.set = set == 0 ? "all" : "ideal";
        qs.unit = g.units[q];
        qs.summary = summaries[si];
        qs.histogram = make_histogram(vs[si], bins, 0.0, hist_hi[q]);
        ++si;
        cr.stats.push_back(std::move(qs));
      }
    }
    add_flow_estimates(r, sc, cls, params, rep, cr);
    rep.classes.push_back(std::move(cr));
  }

  // Growth model per size class (or for "all" when there is one class).
  const std::size_t first = rep.classes.size() > 1 ? 1 : 0;
  for (std::size_t k = first; k < rep.classes.size(); ++k) {
    const int cls = rep.classes.size() > 1 ? static_cast<int>(k - 1) : -1;
    const ClassReport& cr = rep.classes[k];
    ClassGrowth gr;
    gr.name = cr.name;
    gr.diameter = cr.diameter_mean;
    gr.spray_time = cr.find("spray_time_per_cycle", "all")->summary.mean;
    gr.cycle_time = cr.find("cycle_time", "all")->summary.mean;
    double re_sum = 0.0;
    double weighted = 0.0;
    std::size_t re_n = 0;
    for (const auto& p : r.passes) {
      if (p.cycle < 0 || (cls >= 0 && sc.of_particle[p.particle] != cls) ||
          p.entrance_distance <= 0.0 || r.cycles[static_cast<std::size_t>(p.cycle)].t_start < t0) {
        continue;
      }
      re_sum += p.entrance_distance;
      ++re_n;
      weighted += p.duration / std::pow(p.entrance_distance, 3);
    }
    double tc_sum = 0.0;
    for (const auto& c : r.cycles) {
      if ((cls < 0 || sc.of_particle[c.particle] == cls) && c.t_start >= t0) {
        tc_sum += c.duration();
      }
    }
    gr.entrance_distance = re_n ? re_sum / static_cast<double>(re_n) : kNan;
    gr.rate_model = growth_rate_model(gr.spray_time, gr.cycle_time, gr.entrance_distance);
    gr.rate_pass_weighted = tc_sum > 0.0 ? weighted / tc_sum : kNan;
    double flux_sum = 0.0;
    std::size_t flux_n = 0;
    for (std::size_t p = 0; p < r.particles.size(); ++p) {
      const ParticleInfo& pi = r.particles[p];
      if ((cls >= 0 && sc.of_particle[p] != cls) || !pi.has_coating || !(pi.t_last > pi.t_first) ||
          !(pi.diameter > 0.0)) {
        continue;
      }
      flux_sum += (pi.coating_last - pi.coating_first) /
                  ((pi.t_last - pi.t_first) * std::numbers::pi * pi.diameter * pi.diameter);
      ++flux_n;
    }
    gr.has_measured = flux_n > 0;
    gr.measured_flux = flux_n ? flux_sum / static_cast<double>(flux_n) : kNan;
    rep.growth.classes.push_back(gr);
  }
  compute_ratios(rep.growth);
  return rep;
}

std::vector<std::string> write_report(const Report& rep, const AnalysisResult& r,
                                      const AnalysisParams& params, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw InputError(dir + ": cannot create the report directory (" + ec.message() + ")");
  }
  std::vector<std::string> files;
  auto path = [&](const std::string& name) {
    files.push_back(name);
    return (fs::path(dir) / name).string();
  };

  {
    auto out = open_out(path("summary.csv"));
    out << "class,quantity,set,unit,n,clusters,mean,std,rsd,median,min,max,mean_ci_lo,mean_ci_hi,"
           "std_ci_lo,"
           "std_ci_hi,rsd_ci_lo,rsd_ci_hi\n";
    for (const auto& cr : rep.classes) {
      for (const auto& q : cr.stats) {
        const Summary& s = q.summary;
        out << cr.name << ',' << q.quantity << ',' << q.set << ',' << q.unit << ',' << s.n << ','
            << s.clusters << ',' << num(s.mean, 10) << ',' << num(s.std, 10) << ','
            << num(s.rsd, 10) << ',' << num(s.median, 10) << ',' << num(s.min, 10) << ','
            << num(s.max, 10) << ',' << num(s.mean_lo, 10) << ',' << num(s.mean_hi, 10) << ','
            << num(s.std_lo, 10) << ',' << num(s.std_hi, 10) << ',' << num(s.rsd_lo, 10) << ','
            << num(s.rsd_hi, 10) << '\n';
      }
    }
  }
  {
    auto out = open_out(path("histograms.csv"));
    out << "class,quantity,set,unit,bin_lo,bin_hi,count\n";
    for (const auto& cr : rep.classes) {
      for (const auto& q : cr.stats) {
        const Histogram& h = q.histogram;
        for (std::size_t i = 0; i < h.counts.size(); ++i) {
          out << cr.name << ',' << q.quantity << ',' << q.set << ',' << q.unit << ','
              << num(h.lo + static_cast<double>(i) * h.width(), 10) << ','
              << num(h.lo + static_cast<double>(i + 1) * h.width(), 10) << ',' << h.counts[i]
              << '\n';
        }
      }
    }
  }
  {
    // Kaplan-Meier curve per class, from S(0) = 1; lo/hi: the pointwise Greenwood band.
    auto out = open_out(path("ctd_km.csv"));
    out << "class,t_s,survival,lo,hi,at_risk,events,censored\n";
    for (const auto& cr : rep.classes) {
      if (cr.km.n == 0) {
        continue;
      }
      out << cr.name << ",0,1,1,1," << cr.km.n << ",0,0\n";
      for (const auto& p : cr.km.curve) {
        out << cr.name << ',' << num(p.t, 10) << ',' << num(p.survival, 10) << ',' << num(p.lo, 10)
            << ',' << num(p.hi, 10) << ',' << p.at_risk << ',' << p.events << ',' << p.censored
            << '\n';
      }
    }
  }
  if (params.report.write_cycles) {
    auto out = open_out(path("cycles.csv"));
    out << "particle_id,diameter_m,t_start_s,t_end_s,cycle_time_s,time_tube_s,time_fountain_s,time_"
           "downbed_s,"
           "time_horizontal_transport_s,spray_time_s,spray_passes,recirculations,recirculations_"
           "under_edge,"
           "dropbacks,ideal\n";
    for (const auto& c : r.cycles) {
      const auto& p = r.particles[c.particle];
      out << p.id << ',' << p.diameter << ',' << c.t_start << ',' << c.t_end << ',' << c.duration()
          << ',' << c.region_time[0] << ',' << c.region_time[1] << ',' << c.region_time[2] << ','
          << c.region_time[3] << ',' << c.spray_time << ',' << c.spray_passes << ','
          << c.recirculations << ',' << c.recirculations_under_edge << ',' << c.dropbacks << ','
          << (c.ideal() ? 1 : 0) << '\n';
    }
  }
  if (params.report.write_visits) {
    auto out = open_out(path("visits.csv"));
    out << "particle_id,cycle,region,t_in_s,duration_s\n";
    for (const auto& v : r.visits) {
      out << r.particles[v.particle].id << ',' << v.cycle << ',' << region_name(v.region) << ','
          << v.t_in << ',' << v.duration << '\n';
    }
    auto sp = open_out(path("spray_passes.csv"));
    sp << "particle_id,cycle,t_in_s,duration_s,entrance_distance_m\n";
    for (const auto& p : r.passes) {
      sp << r.particles[p.particle].id << ',' << p.cycle << ',' << p.t_in << ',' << p.duration
         << ',' << p.entrance_distance << '\n';
    }
  }
  {
    auto out = open_out(path("growth.csv"));
    out << "class,diameter_m,spray_time_per_cycle_s,cycle_time_s,entrance_distance_m,rate_model_"
           "per_m3,"
           "rate_pass_weighted_per_m3,measured_flux_kg_per_m2s,ratio_model,ratio_pass_weighted,"
           "ratio_measured\n";
    const auto& g = rep.growth;
    for (std::size_t k = 0; k < g.classes.size(); ++k) {
      const auto& c = g.classes[k];
      out << c.name << ',' << num(c.diameter, 10) << ',' << num(c.spray_time, 10) << ','
          << num(c.cycle_time, 10) << ',' << num(c.entrance_distance, 10) << ','
          << num(c.rate_model, 10) << ',' << num(c.rate_pass_weighted, 10) << ','
          << num(c.measured_flux, 10) << ',' << num(g.ratio_model[k], 10) << ','
          << num(g.ratio_pass_weighted[k], 10) << ',' << num(g.ratio_measured[k], 10) << '\n';
    }
  }
  {
    auto out = open_out(path("velocity_field.csv"));
    out << "r_m,z_m,samples,v_r_m_per_s,v_z_m_per_s,speed_m_per_s\n";
    const auto& f = r.field;
    for (int iz = 0; iz < f.nz; ++iz) {
      for (int ir = 0; ir < f.nr; ++ir) {
        const auto i = static_cast<std::size_t>(iz) * static_cast<std::size_t>(f.nr) +
                       static_cast<std::size_t>(ir);
        if (f.count[i] <= 0) {
          continue;
        }
        const double vr = f.sum_vr[i] / f.count[i];
        const double vz = f.sum_vz[i] / f.count[i];
        out << (ir + 0.5) * f.bin << ',' << (iz + 0.5) * f.bin << ',' << f.count[i] << ',' << vr
            << ',' << vz << ',' << std::hypot(vr, vz) << '\n';
      }
    }
  }

  // Plots.
  const std::size_t first = rep.classes.size() > 1 ? 1 : 0;
  {
    svg::Canvas c(720, 440);
    std::vector<Series> series;
    for (std::size_t k = first; k < rep.classes.size(); ++k) {
      const auto& cr = rep.classes[k];
      const auto* q = cr.find("cycle_time", "all");
      series.push_back(
          {&q->histogram, svg::colour(k - first), false,
           cr.name + ": " + num(q->summary.mean, 3) + " s, RSD " + num(q->summary.rsd, 2)});
      if (rep.classes.size() == 1) {
        series.push_back(
            {&cr.find("cycle_time", "ideal")->histogram, svg::colour(1), true, "ideal cycles"});
      }
    }
    plot_histograms(c, {70, 40, 620, 340}, series, 1.0, "cycle time (s)",
                    "Cycle time distribution: " + rep.label);
    c.save(path("ctd.svg"));
  }
  {
    svg::Canvas c(720, 440);
    svg::Axes ax{70, 40, 620, 340, 0.0, 1.0, 0.0, 1.05};
    double xmax = 0.0;
    for (std::size_t k = first; k < rep.classes.size(); ++k) {
      xmax = std::max(xmax, rep.classes[k].km.tau);
    }
    ax.xmax = xmax > 0.0 ? xmax : 1.0;
    ax.draw(c, "cycle time (s)", "fraction of cycles still open, S(t)",
            "Cycle time, Kaplan-Meier (open cycles censored): " + rep.label);
    double ly = ax.top + 14;
    for (std::size_t k = first; k < rep.classes.size(); ++k) {
      const auto& km = rep.classes[k].km;
      if (km.n == 0) {
        continue;
      }
      std::vector<double> s_pts{ax.px(0.0), ax.py(1.0)};
      std::vector<double> lo_pts{ax.px(0.0), ax.py(1.0)};
      std::vector<double> hi_pts{ax.px(0.0), ax.py(1.0)};
      double s_prev = 1.0;
      double lo_prev = 1.0;
      double hi_prev = 1.0;
      for (const auto& p : km.curve) {
        s_pts.insert(s_pts.end(), {ax.px(p.t), ax.py(s_prev), ax.px(p.t), ax.py(p.survival)});
        lo_pts.insert(lo_pts.end(), {ax.px(p.t), ax.py(lo_prev), ax.px(p.t), ax.py(p.lo)});
        hi_pts.insert(hi_pts.end(), {ax.px(p.t), ax.py(hi_prev), ax.px(p.t), ax.py(p.hi)});
        s_prev = p.survival;
        lo_prev = p.lo;
        hi_prev = p.hi;
      }
      s_pts.insert(s_pts.end(), {ax.px(km.tau), ax.py(s_prev)});
      lo_pts.insert(lo_pts.end(), {ax.px(km.tau), ax.py(lo_prev)});
      hi_pts.insert(hi_pts.end(), {ax.px(km.tau), ax.py(hi_prev)});
      const char* colour = svg::colour(k - first);
      c.polyline(s_pts, colour, 1.8);
      c.polyline(lo_pts, colour, 0.8, "3,3");
      c.polyline(hi_pts, colour, 0.8, "3,3");
      c.line(ax.left + ax.width - 300, ly - 4, ax.left + ax.width - 280, ly - 4, colour, 2.0);
      c.text(ax.left + ax.width - 275, ly,
             rep.classes[k].name + ": mean " + num(km.mean, 3) + " s" +
                 (km.last_censored ? " (restricted)" : "") + ", " + std::to_string(km.censored) +
                 " of " + std::to_string(km.n) + " open",
             10);
      ly += 14;
    }
    c.text(ax.left + ax.width - 275, ly, "dashed: pointwise 95 % band (Greenwood)", 10);
    c.save(path("ctd_km.svg"));
  }
  {
    svg::Canvas c(1080, 700);
    const char* names[5] = {"residence_tube", "residence_fountain", "residence_downbed",
                            "residence_horizontal_transport", "spray_residence"};
    const char* titles[5] = {"Wurster tube", "fountain", "downbed", "horizontal transport",
                             "spray zone (per pass)"};
    for (int k = 0; k < 5; ++k) {
      const int column = k % 3;
      const int row = k / 3;
      const double left = 70.0 + column * 345.0;
      const double top = 40.0 + row * 330.0;
      const auto& cr = rep.classes.front();
      std::vector<Series> series{
          {&cr.find(names[k], "all")->histogram, svg::colour(0), false, "all cycles"},
          {&cr.find(names[k], "ideal")->histogram, svg::colour(1), true, "ideal cycles"}};
      plot_histograms(c, {left, top, 270, 250}, series, 1.0, "residence time (s)", titles[k]);
    }
    c.save(path("rtd.svg"));
  }
  {
    svg::Canvas c(720, 440);
    std::vector<Series> series;
    for (std::size_t k = first; k < rep.classes.size(); ++k) {
      const auto* q = rep.classes[k].find("entrance_distance", "all");
      series.push_back({&q->histogram, svg::colour(k - first), false,
                        rep.classes[k].name + ": " + num(1e3 * q->summary.mean, 3) + " mm"});
    }
    plot_histograms(c, {70, 40, 620, 340}, series, 1e3, "entrance distance from the nozzle (mm)",
                    "Spray-zone entrance distance: " + rep.label);
    c.save(path("entrance_distance.svg"));
  }
  write_velocity_svg(r.field, params, rep.bed_surface, path("velocity_field.svg"));

  // summary.json
  {
    auto out = open_out(path("summary.json"));
    out << "{\n  \"label\": " << json_str(rep.label) << ",\n  \"input\": " << json_str(rep.input)
        << ",\n  \"kind\": " << json_str(rep.kind) << ",\n  \"frames\": " << rep.frames
        << ",\n  \"samples\": " << rep.samples << ",\n  \"particles\": " << rep.particles
        << ",\n  \"duration_s\": " << json_num(rep.duration)
        << ",\n  \"bed_surface_m\": " << json_num(rep.bed_surface)
        << ",\n  \"steady_start_s\": " << json_num(rep.steady_start)
        << ",\n  \"steady_detected\": " << (rep.steady_detected ? "true" : "false")
        << ",\n  \"restarts\": " << rep.restarts
        << ",\n  \"open_cycles_dropped\": " << rep.open_cycles_dropped << ",\n  \"notes\": [";
    for (std::size_t i = 0; i < rep.notes.size(); ++i) {
      out << (i ? ", " : "") << json_str(rep.notes[i]);
    }
    out << "],\n  \"parameters\": {";
    bool comma = false;
    for (const auto& s : param_specs()) {
      out << (comma ? "," : "") << "\n    " << json_str(s.key) << ": " << json_str(s.get(params));
      comma = true;
    }
    out << "\n  },\n  \"classes\": [";
    for (std::size_t k = 0; k < rep.classes.size(); ++k) {
      const auto& cr = rep.classes[k];
      out << (k ? "," : "") << "\n    {\"name\": " << json_str(cr.name)
          << ", \"diameter_mean_m\": " << json_num(cr.diameter_mean)
          << ", \"particles\": " << cr.particles << ", \"cycles\": " << cr.cycles
          << ", \"ideal_cycles\": " << cr.ideal_cycles << ",\n     \"stats\": {";
      for (std::size_t i = 0; i < cr.stats.size(); ++i) {
        const auto& q = cr.stats[i];
        const auto& s = q.summary;
        out << (i ? "," : "") << "\n       " << json_str(q.quantity + "." + q.set)
            << ": {\"unit\": " << json_str(q.unit) << ", \"n\": " << s.n
            << ", \"mean\": " << json_num(s.mean) << ", \"std\": " << json_num(s.std)
            << ", \"rsd\": " << json_num(s.rsd) << ", \"median\": " << json_num(s.median)
            << ", \"mean_ci\": [" << json_num(s.mean_lo) << ", " << json_num(s.mean_hi)
            << "], \"std_ci\": [" << json_num(s.std_lo) << ", " << json_num(s.std_hi)
            << "], \"rsd_ci\": [" << json_num(s.rsd_lo) << ", " << json_num(s.rsd_hi) << "]}";
      }
      out << "\n     }}";
    }
    out << "\n  ],\n  \"growth\": [";
    for (std::size_t k = 0; k < rep.growth.classes.size(); ++k) {
      const auto& g = rep.growth.classes[k];
      out << (k ? "," : "") << "\n    {\"class\": " << json_str(g.name)
          << ", \"diameter_m\": " << json_num(g.diameter)
          << ", \"spray_time_per_cycle_s\": " << json_num(g.spray_time)
          << ", \"cycle_time_s\": " << json_num(g.cycle_time)
          << ", \"entrance_distance_m\": " << json_num(g.entrance_distance)
          << ", \"ratio_model\": " << json_num(rep.growth.ratio_model[k])
          << ", \"ratio_pass_weighted\": " << json_num(rep.growth.ratio_pass_weighted[k])
          << ", \"ratio_measured\": " << json_num(rep.growth.ratio_measured[k]) << "}";
    }
    out << "\n  ]\n}\n";
  }

  // index.html
  {
    auto out = open_out(path("index.html"));
    out << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << svg::escape(rep.label)
        << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
           "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}"
           "td:first-child{text-align:left}</style></head><body>\n"
        << "<h1>Wurster analysis: " << svg::escape(rep.label) << "</h1>\n<p>Input <code>"
        << svg::escape(rep.input) << "</code> (" << rep.kind << "): " << rep.frames << " frames, "
        << rep.samples << " samples, " << rep.particles << " particle(s), " << num(rep.duration, 4)
        << " s. Bed surface " << num(1e3 * rep.bed_surface, 4)
        << " mm. Tracks broken by gaps: " << rep.restarts
        << "; incomplete cycles not counted: " << rep.open_cycles_dropped << ".</p>\n";
    for (const auto& n : rep.notes) {
      out << "<p>" << svg::escape(n) << "</p>\n";
    }
    out << "<p>Steady window from " << num(rep.steady_start, 5) << " s to " << num(r.t_last, 5)
        << " s: "
        << (rep.steady_detected
                ? "MSER-5 on the rate of tube entries from below (" +
                      std::to_string(rep.steady_truncated) + " of " +
                      std::to_string(rep.steady_batches) + " batches of " +
                      num(5 * params.steady.bin, 3) + " s dropped)"
                : (params.steady.start_auto ? std::string("the data are too short for the "
                                                          "steady-state test (all of it is used)")
                                            : std::string("steady.start_s")))
        << ". Cycles, visits and passes before it are left out of every statistic.</p>\n";
    out << "<h2>Cycles</h2>\n<table><tr><th>class</th><th>d (mm)</th><th>cycles</th><th>ideal</th>"
           "<th>CTD mean (s)</th><th>95% CI</th><th>std (s)</th><th>RSD</th><th>tube fraction</th>"
           "<th>recirculations / cycle</th><th>spray residence / pass (s)</th><th>entrance "
           "distance (mm)</th></tr>\n";
    for (const auto& cr : rep.classes) {
      const auto& ct = cr.find("cycle_time", "all")->summary;
      out << "<tr><td>" << svg::escape(cr.name) << "</td><td>" << num(1e3 * cr.diameter_mean, 4)
          << "</td><td>" << cr.cycles << "</td><td>" << cr.ideal_cycles << "</td><td>"
          << num(ct.mean, 4) << "</td><td>" << num(ct.mean_lo, 4) << " - " << num(ct.mean_hi, 4)
          << "</td><td>" << num(ct.std, 4) << "</td><td>" << num(ct.rsd, 3) << "</td><td>"
          << num(cr.find("tube_fraction", "all")->summary.mean, 3) << "</td><td>"
          << num(cr.find("recirculations_per_cycle", "all")->summary.mean, 3) << "</td><td>"
          << num(cr.find("spray_residence", "all")->summary.mean, 4) << "</td><td>"
          << num(1e3 * cr.find("entrance_distance", "all")->summary.mean, 4) << "</td></tr>\n";
    }
    out << "</table>\n<h3>Mean cycle time without waiting for closed cycles</h3>\n"
           "<table><tr><th>class</th><th>closed cycles: mean (s)</th><th>95% CI</th>"
           "<th>Kaplan-Meier: cycles</th><th>open (censored)</th><th>mean (s)</th><th>95% "
           "CI</th><th>median (s)</th><th>95% CI</th><th>Little's law: mean (s)</th><th>95% "
           "CI</th></tr>\n";
    for (const auto& cr : rep.classes) {
      const auto& ct = cr.find("cycle_time", "all")->summary;
      const auto& li = cr.find("cycle_time_little", "all")->summary;
      const auto& km = cr.km;
      out << "<tr><td>" << svg::escape(cr.name) << "</td><td>" << num(ct.mean, 4) << "</td><td>"
          << num(ct.mean_lo, 4) << " - " << num(ct.mean_hi, 4) << "</td><td>" << km.n << "</td><td>"
          << km.censored << "</td><td>" << num(km.mean, 4) << (km.last_censored ? "*" : "")
          << "</td><td>" << num(km.mean_lo, 4) << " - " << num(km.mean_hi, 4) << "</td><td>"
          << num(km.median, 4) << "</td><td>" << num(km.median_lo, 4) << " - "
          << num(km.median_hi, 4) << "</td><td>" << num(li.mean, 4) << "</td><td>"
          << num(li.mean_lo, 4) << " - " << num(li.mean_hi, 4) << "</td></tr>\n";
    }
    out << "</table>\n<p>Kaplan-Meier: closed cycles and the cycles still open at the end "
           "(or at a gap) as right-censored, over the cycles that start in the steady window; "
           "* the largest observation is censored, so the mean is restricted to it and "
           "underestimates. Little's law: pellets present (time-averaged) over cycle starts "
           "per second, interval from "
        << params.steady.batches
        << " batch means. Definitions: docs/models/analysis.md.</p>\n"
           "<img src=\"ctd_km.svg\" alt=\"Kaplan-Meier cycle time\"><br>\n";
    out << "<h2>Residence time per visit "
           "(s)</h2>\n<table><tr><th>class</th><th>region</th>"
           "<th>all: n</th><th>mean</th><th>95% CI</th><th>ideal: n</th><th>mean</th>"
           "<th>Little's law: entries</th><th>mean</th><th>95% CI</th></tr>\n";
    for (const auto& cr : rep.classes) {
      for (const char* q : {"residence_tube", "residence_fountain", "residence_downbed",
                            "residence_horizontal_transport", "spray_residence"}) {
        const auto& a = cr.find(q, "all")->summary;
        const auto& i = cr.find(q, "ideal")->summary;
        out << "<tr><td>" << svg::escape(cr.name) << "</td><td>" << q << "</td><td>" << a.n
            << "</td><td>" << num(a.mean, 4) << "</td><td>" << num(a.mean_lo, 4) << " - "
            << num(a.mean_hi, 4) << "</td><td>" << i.n << "</td><td>" << num(i.mean, 4);
        const auto* l = cr.find(std::string(q) + "_little", "all");
        if (l != nullptr) {
          out << "</td><td>" << l->summary.n << "</td><td>" << num(l->summary.mean, 4)
              << "</td><td>" << num(l->summary.mean_lo, 4) << " - " << num(l->summary.mean_hi, 4);
        } else {
          out << "</td><td></td><td></td><td>";
        }
        out << "</td></tr>\n";
      }
    }
    out << "</table>\n<h2>Coating growth (docs/cases.md, the growth "
           "model)</h2>\n<table><tr><th>class</th>"
           "<th>t_s / cycle (s)</th><th>t_c (s)</th><th>r_e (mm)</th><th>ratio, model</th>"
           "<th>ratio, pass-weighted</th><th>ratio, measured</th></tr>\n";
    for (std::size_t k = 0; k < rep.growth.classes.size(); ++k) {
      const auto& g = rep.growth.classes[k];
      out << "<tr><td>" << svg::escape(g.name) << "</td><td>" << num(g.spray_time, 4) << "</td><td>"
          << num(g.cycle_time, 4) << "</td><td>" << num(1e3 * g.entrance_distance, 4) << "</td><td>"
          << num(rep.growth.ratio_model[k], 4) << "</td><td>"
          << num(rep.growth.ratio_pass_weighted[k], 4) << "</td><td>"
          << num(rep.growth.ratio_measured[k], 4) << "</td></tr>\n";
    }
    out << "</table>\n<p>Ratios are film-thickness growth rates relative to the first class.</p>\n"
           "<h2>Plots</h2>\n<img src=\"ctd.svg\" alt=\"cycle time distribution\"><br>\n"
           "<img src=\"rtd.svg\" alt=\"residence time distributions\"><br>\n"
           "<img src=\"entrance_distance.svg\" alt=\"entrance distance\"><br>\n"
           "<img src=\"velocity_field.svg\" alt=\"velocity field\">\n<h2>Tables</h2>\n<ul>\n";
    for (const auto& f : files) {
      if (f.ends_with(".csv") || f.ends_with(".json")) {
        out << "<li><a href=\"" << f << "\">" << f << "</a></li>\n";
      }
    }
    out << "</ul>\n</body></html>\n";
  }
  return files;
}

std::vector<std::string> write_comparison(const std::vector<Report>& reports,
                                          const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw InputError(dir + ": cannot create the report directory (" + ec.message() + ")");
  }
  std::vector<std::string> files;
  auto path = [&](const std::string& name) {
    files.push_back(name);
    return (fs::path(dir) / name).string();
  };
  struct Row {
    const Report* rep;
    const ClassReport* cls;
  };
  std::vector<Row> rows;
  for (const auto& r : reports) {
    for (const auto& c : r.classes) {
      rows.push_back({&r, &c});
    }
  }
  {
    auto out = open_out(path("compare.csv"));
    out << "label,input,class,diameter_mean_m,particles,cycles,ideal_cycles,cycle_time_mean_s,"
           "cycle_time_ci_lo_s,"
           "cycle_time_ci_hi_s,cycle_time_std_s,cycle_time_rsd,tube_fraction,recirculations_per_"
           "cycle,"
           "residence_tube_s,residence_fountain_s,residence_downbed_s,residence_horizontal_"
           "transport_s,"
           "spray_residence_s,entrance_distance_m\n";
    for (const auto& row : rows) {
      const auto& c = *row.cls;
      const auto& ct = c.find("cycle_time", "all")->summary;
      out << row.rep->label << ',' << row.rep->input << ',' << c.name << ','
          << num(c.diameter_mean, 10) << ',' << c.particles << ',' << c.cycles << ','
          << c.ideal_cycles << ',' << num(ct.mean, 10) << ',' << num(ct.mean_lo, 10) << ','
          << num(ct.mean_hi, 10) << ',' << num(ct.std, 10) << ',' << num(ct.rsd, 10);
      for (const char* q :
           {"tube_fraction", "recirculations_per_cycle", "residence_tube", "residence_fountain",
            "residence_downbed", "residence_horizontal_transport", "spray_residence",
            "entrance_distance"}) {
        out << ',' << num(c.find(q, "all")->summary.mean, 10);
      }
      out << '\n';
    }
  }
  {
    svg::Canvas c(760, 460);
    std::vector<Series> series;
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto* q = rows[i].cls->find("cycle_time", "all");
      series.push_back(
          {&q->histogram, svg::colour(i), false,
           rows[i].rep->label + " " + rows[i].cls->name + ": " + num(q->summary.mean, 3) + " s"});
    }
    plot_histograms(c, {70, 40, 660, 350}, series, 1.0, "cycle time (s)",
                    "Cycle time distributions");
    c.save(path("compare_ctd.svg"));
  }
  {
    const double w = std::max(400.0, 90.0 * static_cast<double>(rows.size()) + 120.0);
    svg::Canvas c(w, 440);
    double ymax = 0.0;
    for (const auto& row : rows) {
      const auto& s = row.cls->find("cycle_time", "all")->summary;
      ymax = std::max(
          {ymax, std::isfinite(s.mean_hi) ? s.mean_hi : 0.0, std::isfinite(s.mean) ? s.mean : 0.0});
    }
    svg::Axes ax{70,      40,
                 w - 110, 300,
                 0.0,     static_cast<double>(rows.size()),
                 0.0,     ymax > 0 ? 1.15 * ymax : 1.0};
    ax.draw(c, "", "mean cycle time (s)", "Mean cycle time with bootstrap interval");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& s = rows[i].cls->find("cycle_time", "all")->summary;
      const double x0 = ax.px(static_cast<double>(i) + 0.2);
      const double x1 = ax.px(static_cast<double>(i) + 0.8);
      if (std::isfinite(s.mean)) {
        c.rect(x0, ax.py(s.mean), x1 - x0, ax.py(0.0) - ax.py(s.mean), svg::colour(i), "none", 0.8);
      }
      if (std::isfinite(s.mean_lo)) {
        const double xm = 0.5 * (x0 + x1);
        c.line(xm, ax.py(s.mean_lo), xm, ax.py(s.mean_hi), "#222", 1.5);
        c.line(xm - 6, ax.py(s.mean_lo), xm + 6, ax.py(s.mean_lo), "#222", 1.5);
        c.line(xm - 6, ax.py(s.mean_hi), xm + 6, ax.py(s.mean_hi), "#222", 1.5);
      }
      c.text(0.5 * (x0 + x1), ax.top + ax.height + 16, rows[i].rep->label, 10, "middle");
      c.text(0.5 * (x0 + x1), ax.top + ax.height + 30, rows[i].cls->name, 9, "middle");
    }
    c.save(path("compare_means.svg"));
  }
  {
    auto out = open_out(path("index.html"));
    out << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Wurster "
           "comparison</title>\n"
           "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
           "td,th{border:1px solid #ccc;padding:3px "
           "8px;text-align:right}th{background:#f3f3f3}</style></head><body>\n"
           "<h1>Wurster "
           "comparison</h1>\n<table><tr><th>label</th><th>class</th><th>cycles</th><th>CTD mean "
           "(s)</th>"
           "<th>95% CI</th><th>RSD</th><th>tube fraction</th><th>recirculations / cycle</th>"
           "<th>spray residence (s)</th><th>entrance distance (mm)</th></tr>\n";
    for (const auto& row : rows) {
      const auto& c = *row.cls;
      const auto& ct = c.find("cycle_time", "all")->summary;
      out << "<tr><td>" << svg::escape(row.rep->label) << "</td><td>" << svg::escape(c.name)
          << "</td><td>" << c.cycles << "</td><td>" << num(ct.mean, 4) << "</td><td>"
          << num(ct.mean_lo, 4) << " - " << num(ct.mean_hi, 4) << "</td><td>" << num(ct.rsd, 3)
          << "</td><td>" << num(c.find("tube_fraction", "all")->summary.mean, 3) << "</td><td>"
          << num(c.find("recirculations_per_cycle", "all")->summary.mean, 3) << "</td><td>"
          << num(c.find("spray_residence", "all")->summary.mean, 4) << "</td><td>"
          << num(1e3 * c.find("entrance_distance", "all")->summary.mean, 4) << "</td></tr>\n";
    }
    out << "</table>\n<img src=\"compare_ctd.svg\" alt=\"cycle time distributions\"><br>\n"
           "<img src=\"compare_means.svg\" alt=\"mean cycle times\">\n<p><a "
           "href=\"compare.csv\">compare.csv</a></p>\n"
           "</body></html>\n";
  }
  return files;
}

}  // namespace wurster::analysis
