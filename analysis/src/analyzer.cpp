#include "wurster/analysis/analyzer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {
namespace {

// Bisection steps for a boundary crossing between two samples: 2^-20 of the sample
// interval is 1e-8 s at 100 Hz, far below any residence time of interest.
constexpr int kBisectionSteps = 20;
// Ids below this are looked up in a flat table (4 bytes each, 64 MiB at most).
constexpr std::uint64_t kDenseIdLimit = std::uint64_t{1} << 24;

}  // namespace

struct Analyzer::State {
  double t_last = 0.0;
  std::array<double, 3> p_last{};
  bool active = false;
  double segment_start = 0.0;  // first sample of the current gap-free stretch
  Region segment_first = Region::kHorizontal;
  // Base region.
  Region region = Region::kHorizontal;
  Region nominal_last = Region::kHorizontal;
  bool region_start_known = false;
  bool pending = false;
  double region_since = 0.0;
  double cross_time = 0.0;
  std::array<double, 3> cross_p{};
  bool cross_from_gap = false;  // the last point before the crossing lay under the tube
  // Spray cone.
  bool spray = false;
  bool spray_nominal_last = false;
  bool spray_start_known = false;
  double spray_since = 0.0;
  double spray_entry_distance = 0.0;
  double spray_cross_time = 0.0;
  std::array<double, 3> spray_cross_p{};
  // Cycle in progress.
  bool cycle_open = false;
  bool visited_downbed = false;
  bool outside_footprint = false;
  Cycle cycle;
  std::vector<Visit> visits;
  std::vector<SprayPass> passes;
};

Analyzer::Analyzer(const AnalysisParams& params, double bed_surface)
    : params_(params), regions_(params.geometry, bed_surface) {
  result_.bed_surface = bed_surface;
  auto& f = result_.field;
  f.bin = params.field.bin;
  f.nr = static_cast<int>(std::ceil(params.field.r_max / f.bin));
  f.nz = static_cast<int>(std::ceil(params.field.z_max / f.bin));
  const auto cells = static_cast<std::size_t>(f.nr) * static_cast<std::size_t>(f.nz);
  f.count.assign(cells, 0.0);
  f.sum_vr.assign(cells, 0.0);
  f.sum_vz.assign(cells, 0.0);
}

Analyzer::~Analyzer() = default;

std::uint32_t Analyzer::index_of(std::uint64_t id) {
  std::uint32_t* slot = nullptr;
  if (id < kDenseIdLimit) {
    if (id >= dense_index_.size()) {
      dense_index_.resize(std::max<std::size_t>(id + 1, 2 * dense_index_.size()), 0);
    }
    slot = &dense_index_[id];
  } else {
    slot = &sparse_index_[id];
  }
  if (*slot == 0) {
    states_.emplace_back();
    ParticleInfo info;
    info.id = id;
    result_.particles.push_back(info);
    *slot = static_cast<std::uint32_t>(states_.size());
  }
  return *slot - 1;
}

void Analyzer::restart(State& s, std::uint32_t index, double t, const double* p) {
  (void)index;
  s.active = true;
  s.t_last = t;
  s.p_last = {p[0], p[1], p[2]};
  s.region = regions_.classify(p[0], p[1], p[2]);
  s.segment_start = t;
  s.segment_first = s.region;
  s.nominal_last = s.region;
  s.region_start_known = false;
  s.pending = false;
  s.spray = regions_.in_spray(p[0], p[1], p[2], 0.0);
  s.spray_nominal_last = s.spray;
  s.spray_start_known = false;
  s.cycle_open = false;
  s.visited_downbed = false;
  s.outside_footprint = false;
  s.visits.clear();
}

void Analyzer::drop_cycle(State& s, std::uint32_t index) {
  TrackSegment seg;
  seg.t_start = s.segment_start;
  seg.t_end = s.t_last;
  seg.particle = index;
  seg.first = s.segment_first;
  seg.last = s.region;
  result_.segments.push_back(seg);
  if (s.cycle_open) {
    ++result_.open_cycles_dropped;
    result_.open_cycles.push_back(OpenCycle{s.cycle.t_start, s.t_last, index});
  }
  s.cycle_open = false;
  s.visits.clear();
  for (auto& pass : s.passes) {
    result_.passes.push_back(pass);
  }
  s.passes.clear();
}

void Analyzer::close_cycle(State& s, std::uint32_t index, double t_end) {
  (void)index;
  const auto ci = static_cast<std::uint32_t>(result_.cycles.size());
  s.cycle.t_end = t_end;
  for (auto& v : s.visits) {
    v.cycle = ci;
    result_.visits.push_back(v);
  }
  for (auto& pass : s.passes) {
    pass.cycle = ci;
    result_.passes.push_back(pass);
  }
  s.visits.clear();
  s.passes.clear();
  result_.cycles.push_back(s.cycle);
  s.cycle_open = false;
}

void Analyzer::commit_region(State& s, std::uint32_t index, Region to) {
  const double t = s.cross_time;
  const Region from = s.region;
  if (s.region_start_known && s.cycle_open) {
    const double duration = t - s.region_since;
    s.cycle.region_time[static_cast<std::size_t>(from)] += duration;
    Visit v;
    v.t_in = s.region_since;
    v.duration = duration;
    v.particle = index;
    v.region = from;
    s.visits.push_back(v);
  }
  // Through the bottom edge: the last point of horizontal transport was in the gap under
  // the tube (a crossing through the tube wall from the annulus is not an entry from below).
  const bool from_below = from == Region::kHorizontal && to == Region::kTube && s.cross_from_gap;
  if (from == Region::kFountain && to == Region::kTube && s.cycle_open) {
    ++s.cycle.dropbacks;
  }
  s.region = to;
  s.region_since = t;
  s.region_start_known = true;
  s.pending = false;
  if (to == Region::kHorizontal) {
    s.outside_footprint = false;
  }
  Transition tr;
  tr.t = t;
  tr.particle = index;
  tr.from = from;
  tr.to = to;
  if (from_below) {
    tr.flags |= Transition::kFromBelow;
    if (s.cycle_open && s.visited_downbed) {
      close_cycle(s, index, t);
      tr.flags |= Transition::kCycleClosed;
    } else if (!s.cycle_open) {
      tr.flags |= Transition::kCycleOpened;
    }
    if (s.cycle_open) {
      ++s.cycle.recirculations;
      if (s.outside_footprint) {
        ++s.cycle.recirculations_under_edge;
      }
    } else {
      s.cycle = Cycle{};
      s.cycle.t_start = t;
      s.cycle.particle = index;
      s.cycle_open = true;
      s.visited_downbed = false;
      s.visits.clear();
    }
  }
  if (to == Region::kDownbed) {
    s.visited_downbed = true;
  }
  result_.transitions.push_back(tr);
}

void Analyzer::commit_spray(State& s, std::uint32_t index, bool inside) {
  const double t = s.spray_cross_time;
  if (inside) {
    s.spray = true;
    s.spray_since = t;
    s.spray_start_known = true;
    s.spray_entry_distance =
        regions_.nozzle_distance(s.spray_cross_p[0], s.spray_cross_p[1], s.spray_cross_p[2]);
    return;
  }
  s.spray = false;
  if (!s.spray_start_known) {
    return;
  }
  SprayPass pass;
  pass.t_in = s.spray_since;
  pass.duration = t - s.spray_since;
  pass.entrance_distance = s.spray_entry_distance;
  pass.particle = index;
  if (s.cycle_open) {
    s.cycle.spray_time += pass.duration;
    ++s.cycle.spray_passes;
    s.passes.push_back(pass);
  } else {
    result_.passes.push_back(pass);
  }
}

void Analyzer::step(State& s, std::uint32_t index, double t, const double* p) {
  if (t - s.t_last > params_.detection.max_gap) {
    drop_cycle(s, index);
    ++result_.restarts;
    restart(s, index, t, p);
    return;
  }
  const double x = p[0];
  const double y = p[1];
  const double z = p[2];
  const double m = params_.detection.hysteresis;
  const double dt = t - s.t_last;
  const auto& a = s.p_last;
  auto at = [&](double f, int k) {
    return a[static_cast<std::size_t>(k)] + f * (p[k] - a[static_cast<std::size_t>(k)]);
  };

  // Base region.
  const Region n = regions_.classify(x, y, z);
  bool base_commit = false;
  if (s.nominal_last == s.region && n != s.region) {
    double lo = 0.0;
    double hi = 1.0;
    for (int i = 0; i < kBisectionSteps; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (regions_.classify(at(mid, 0), at(mid, 1), at(mid, 2)) == s.region) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    s.cross_time = s.t_last + hi * dt;
    s.cross_p = {at(hi, 0), at(hi, 1), at(hi, 2)};
    const double rl = regions_.tube_radius();
    s.cross_from_gap = at(lo, 0) * at(lo, 0) + at(lo, 1) * at(lo, 1) < rl * rl;
  }
  if (n == s.region) {
    s.pending = false;
  } else if (!regions_.contains(s.region, x, y, z, m)) {
    s.pending = true;
    base_commit = t - s.cross_time >= params_.detection.min_dwell;
  }
  s.nominal_last = n;

  // Spray cone.
  const bool sn = regions_.in_spray(x, y, z, 0.0);
  bool spray_commit = false;
  if (s.spray_nominal_last == s.spray && sn != s.spray) {
    // The last sample is on the committed side (spray_nominal_last == spray), so the cone's
    // crossing() bisects from that side.
    const double hi = regions_.spray_cone().crossing(Eigen::Vector3d(a[0], a[1], a[2]),
                                                     Eigen::Vector3d(x, y, z), kBisectionSteps);
    s.spray_cross_time = s.t_last + hi * dt;
    s.spray_cross_p = {at(hi, 0), at(hi, 1), at(hi, 2)};
  }
  if (sn != s.spray) {
    const bool beyond_band =
        s.spray ? !regions_.in_spray(x, y, z, m) : regions_.in_spray(x, y, z, -m);
    if (beyond_band) {
      spray_commit = t - s.spray_cross_time >= params_.detection.min_dwell;
    }
  }
  s.spray_nominal_last = sn;

  // Apply the two changes in the order they happened.
  if (base_commit && spray_commit && s.spray_cross_time < s.cross_time) {
    commit_spray(s, index, sn);
    commit_region(s, index, n);
  } else {
    if (base_commit) {
      commit_region(s, index, n);
    }
    if (spray_commit) {
      commit_spray(s, index, sn);
    }
  }
  if (s.region == Region::kHorizontal) {
    const double rf = regions_.tube_radius() + m;
    if (x * x + y * y > rf * rf) {
      s.outside_footprint = true;
    }
  }
  s.t_last = t;
  s.p_last = {x, y, z};
}

void Analyzer::add_frame(const FrameView& f) {
  const std::size_t n = f.id.size();
  if (f.position.size() != 3 * n || (!f.velocity.empty() && f.velocity.size() != 3 * n) ||
      (!f.diameter.empty() && f.diameter.size() != n) ||
      (!f.coating_mass.empty() && f.coating_mass.size() != n)) {
    throw InputError("frame at t = " + std::to_string(f.time) +
                     " s: position/velocity/diameter/coating sizes do not match " +
                     std::to_string(n) + " particles");
  }
  if (any_frame_ && !(f.time > last_time_)) {
    throw InputError("frame at t = " + std::to_string(f.time) +
                     " s: time does not increase (previous frame " + std::to_string(last_time_) +
                     " s)");
  }
  if (!any_frame_) {
    result_.t_first = f.time;
  }
  any_frame_ = true;
  last_time_ = f.time;
  result_.t_last = f.time;
  ++result_.frames;
  result_.samples += n;

  auto& field = result_.field;
  const double inv_bin = 1.0 / field.bin;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t index = index_of(f.id[i]);
    State& s = states_[index];
    ParticleInfo& info = result_.particles[index];
    const double* p = f.position.data() + 3 * i;
    if (!f.diameter.empty()) {
      info.diameter = f.diameter[i];
    }
    if (!s.active) {
      info.t_first = f.time;
      if (!f.coating_mass.empty()) {
        info.coating_first = f.coating_mass[i];
        info.has_coating = true;
      }
      restart(s, index, f.time, p);
    } else {
      step(s, index, f.time, p);
    }
    info.t_last = f.time;
    if (!f.coating_mass.empty()) {
      info.coating_last = f.coating_mass[i];
    }

    if (!f.velocity.empty()) {
      const double r = std::sqrt(p[0] * p[0] + p[1] * p[1]);
      const double fr = r * inv_bin;
      const double fz = p[2] * inv_bin;
      if (fr < field.nr && fz >= 0.0 && fz < field.nz) {
        const auto cell = static_cast<std::size_t>(fz) * static_cast<std::size_t>(field.nr) +
                          static_cast<std::size_t>(fr);
        const double* v = f.velocity.data() + 3 * i;
        field.count[cell] += 1.0;
        field.sum_vr[cell] += r > 0.0 ? (p[0] * v[0] + p[1] * v[1]) / r : 0.0;
        field.sum_vz[cell] += v[2];
      }
    }
  }
}

AnalysisResult Analyzer::finish() {
  for (std::size_t i = 0; i < states_.size(); ++i) {
    drop_cycle(states_[i], static_cast<std::uint32_t>(i));
  }
  states_.clear();
  dense_index_.clear();
  sparse_index_.clear();
  any_frame_ = false;
  AnalysisResult out = std::move(result_);
  result_ = AnalysisResult{};
  return out;
}

BedSurfaceEstimator::BedSurfaceEstimator(const GeometryParams& geometry)
    : geometry_(geometry),
      solid_volume_(
          static_cast<std::size_t>(std::ceil((geometry.gap + geometry.tube_length) / 0.001)), 0.0) {
}

void BedSurfaceEstimator::add_frame(const FrameView& f) {
  const double radius = 0.5 * geometry_.tube_diameter;
  const std::size_t n = f.id.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = f.position.data() + 3 * i;
    if (p[0] * p[0] + p[1] * p[1] < radius * radius || p[2] < 0.0) {
      continue;
    }
    const auto k = static_cast<std::size_t>(p[2] / slice_);
    if (k >= solid_volume_.size()) {
      continue;
    }
    const double d = f.diameter.empty() ? 0.0 : f.diameter[i];
    solid_volume_[k] += std::numbers::pi / 6.0 * d * d * d;
  }
  ++frames_;
}

double BedSurfaceEstimator::estimate() const {
  const double radius = 0.5 * geometry_.tube_diameter;
  const auto& g = geometry_;
  // Particle centres are binned in 1 mm slices; a pellet is about 2 mm, so the fraction is
  // averaged over 5 slices (5 mm) before the threshold is applied.
  const std::size_t n = solid_volume_.size();
  double best = -1.0;
  for (std::size_t k = 0; k < n; ++k) {
    double solid = 0.0;
    double volume = 0.0;
    for (std::size_t j = (k >= 2 ? k - 2 : 0); j <= std::min(n - 1, k + 2); ++j) {
      const double z = (static_cast<double>(j) + 0.5) * slice_;
      const double wall = 0.5 * g.vessel_bottom_diameter +
                          0.5 * (g.vessel_top_diameter - g.vessel_bottom_diameter) *
                              std::min(z / g.cone_height, 1.0);
      volume += std::numbers::pi * (wall * wall - radius * radius) * slice_;
      solid += solid_volume_[j];
    }
    if (frames_ == 0 || volume <= 0.0) {
      continue;
    }
    const double fraction = solid / (static_cast<double>(frames_) * volume);
    if (fraction >= g.bed_solids_fraction) {
      best = (static_cast<double>(k) + 1.0) * slice_;
    }
  }
  if (best < 0.0) {
    throw InputError(
        "geometry.bed_surface_mm = auto: no level of the annulus reaches solids "
        "fraction " +
        std::to_string(g.bed_solids_fraction) +
        " (geometry.bed_solids_fraction); give the height instead");
  }
  return best;
}

}  // namespace wurster::analysis
