#include "wurster/analysis/estimators.hpp"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>

namespace wurster::analysis {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Index of the interval [edges[j], edges[j+1]) holding t; -1 before the first edge,
// n at or after the last one.
std::ptrdiff_t interval_of(const std::vector<double>& edges, double t) {
  const auto it = std::upper_bound(edges.begin(), edges.end(), t);
  return static_cast<std::ptrdiff_t>(it - edges.begin()) - 1;
}

// Accumulates a step function sum_e sign_e * H(t - t_e) integrated over each interval:
// partial[j] for the part of the interval where a change inside it applies, step[j] for the
// changes that apply to all later intervals (carried by a cumulative sum in finish()).
struct StepIntegral {
  const std::vector<double>& edges;
  std::vector<double> partial;
  std::vector<double> step;  // step[j + 1]: change that applies from interval j + 1 on
  explicit StepIntegral(const std::vector<double>& e)
      : edges(e), partial(e.size() - 1, 0.0), step(e.size(), 0.0) {}
  void add(double t, double sign) {
    const std::ptrdiff_t j = interval_of(edges, t);
    const auto n = static_cast<std::ptrdiff_t>(partial.size());
    if (j >= n) {
      return;
    }
    if (j < 0) {
      step[0] += sign;
      return;
    }
    const auto u = static_cast<std::size_t>(j);
    partial[u] += sign * (edges[u + 1] - t);
    step[u + 1] += sign;
  }
  std::vector<double> finish() const {
    std::vector<double> out(partial.size());
    double level = 0.0;
    for (std::size_t j = 0; j < partial.size(); ++j) {
      level += step[j];
      out[j] = partial[j] + level * (edges[j + 1] - edges[j]);
    }
    return out;
  }
};

}  // namespace

double student_t_quantile(double dof, double p) {
  if (!(dof > 0.0) || !(p > 0.0 && p < 1.0)) {
    return kNan;
  }
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    return kNan;
  }
  return boost::math::quantile(boost::math::normal_distribution<double>(), p);
}

FlowSeries flow_series(const AnalysisResult& r, std::vector<double> edges,
                       const std::function<bool(std::uint32_t)>& keep) {
  FlowSeries f;
  f.edges = std::move(edges);
  if (f.edges.size() < 2) {
    f.edges.clear();
    return f;
  }
  const std::size_t n = f.size();
  auto kept = [&](std::uint32_t p) { return !keep || keep(p); };
  std::vector<StepIntegral> occupancy;
  occupancy.reserve(kRegionCount);
  for (int k = 0; k < kRegionCount; ++k) {
    occupancy.emplace_back(f.edges);
  }
  for (auto& e : f.entries) {
    e.assign(n, 0.0);
  }
  f.cycle_starts.assign(n, 0.0);
  f.tube_entries_below.assign(n, 0.0);
  auto count = [&](std::vector<double>& v, double t) {
    const std::ptrdiff_t j = interval_of(f.edges, t);
    if (j >= 0 && j < static_cast<std::ptrdiff_t>(n)) {
      v[static_cast<std::size_t>(j)] += 1.0;
    }
  };
  for (const TrackSegment& s : r.segments) {
    if (!kept(s.particle)) {
      continue;
    }
    occupancy[static_cast<std::size_t>(s.first)].add(s.t_start, 1.0);
    occupancy[static_cast<std::size_t>(s.last)].add(s.t_end, -1.0);
  }
  for (const Transition& t : r.transitions) {
    if (!kept(t.particle)) {
      continue;
    }
    occupancy[static_cast<std::size_t>(t.from)].add(t.t, -1.0);
    occupancy[static_cast<std::size_t>(t.to)].add(t.t, 1.0);
    count(f.entries[static_cast<std::size_t>(t.to)], t.t);
    if (t.flags & Transition::kFromBelow) {
      count(f.tube_entries_below, t.t);
    }
    if (t.flags & (Transition::kCycleOpened | Transition::kCycleClosed)) {
      count(f.cycle_starts, t.t);
    }
  }
  for (int k = 0; k < kRegionCount; ++k) {
    f.holdup[static_cast<std::size_t>(k)] = occupancy[static_cast<std::size_t>(k)].finish();
  }
  f.present.assign(n, 0.0);
  for (const auto& h : f.holdup) {
    for (std::size_t j = 0; j < n; ++j) {
      f.present[j] += h[j];
    }
  }
  return f;
}

RatioEstimate little_ratio(std::span<const double> holdup, std::span<const double> entries,
                           double length, double confidence) {
  RatioEstimate e;
  e.batches = std::min(holdup.size(), entries.size());
  e.value = e.se = e.lo = e.hi = kNan;
  if (e.batches == 0 || !(length > 0.0)) {
    return e;
  }
  const double b = static_cast<double>(e.batches);
  double sum_l = 0.0;
  double sum_r = 0.0;
  for (std::size_t j = 0; j < e.batches; ++j) {
    sum_l += holdup[j] / length;
    sum_r += entries[j] / length;
    e.events += entries[j];
  }
  e.numerator = sum_l / b;
  e.denominator = sum_r / b;
  if (!(e.denominator > 0.0)) {
    return e;
  }
  e.value = e.numerator / e.denominator;
  if (e.batches < 2) {
    return e;
  }
  // Residuals d_j = L_j - W lambda_j; the variance of their mean from the lag-0 and lag-1
  // autocovariances, (g0 + 2 (1 - 1/B) g1) / B: the variance of the mean of a stationary
  // series (Brockwell & Davis, Time Series: Theory and Methods, 1991, sec. 7.1) truncated
  // after lag 1. Batches of a short window are about one cycle long, so neighbours are
  // correlated (negatively for cycles more regular than exponential; without the lag-1
  // term the intervals of the Monte Carlo test are 20-60 % too wide); batches two apart
  // are not. Where the estimate is not positive, g0 / B alone.
  std::vector<double> d(e.batches);
  double mean_d = 0.0;
  for (std::size_t j = 0; j < e.batches; ++j) {
    d[j] = holdup[j] / length - e.value * entries[j] / length;
    mean_d += d[j] / b;
  }
  double g0 = 0.0;
  double g1 = 0.0;
  for (std::size_t j = 0; j < e.batches; ++j) {
    g0 += (d[j] - mean_d) * (d[j] - mean_d);
    if (j + 1 < e.batches) {
      g1 += (d[j] - mean_d) * (d[j + 1] - mean_d);
    }
  }
  g0 /= b - 1.0;
  g1 /= b - 1.0;
  double var = g0 + 2.0 * (1.0 - 1.0 / b) * g1;
  if (!(var > 0.0)) {
    var = g0;
  }
  e.se = std::sqrt(var / b) / e.denominator;
  const double t = student_t_quantile(b - 1.0, 0.5 + 0.5 * confidence);
  e.lo = e.value - t * e.se;
  e.hi = e.value + t * e.se;
  return e;
}

KaplanMeier kaplan_meier(std::span<const double> time, std::span<const std::uint8_t> event,
                         double confidence) {
  KaplanMeier km;
  km.n = time.size();
  km.mean = km.mean_se = km.mean_lo = km.mean_hi = kNan;
  km.median = km.median_lo = km.median_hi = kNan;
  if (time.empty()) {
    return km;
  }
  std::vector<std::size_t> order(time.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Ascending time; at a tie events first, so a censoring at t counts as at risk at t.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return time[a] < time[b] || (time[a] == time[b] && event[a] > event[b]);
  });
  const double z = normal_quantile(0.5 + 0.5 * confidence);
  km.tau = time[order.back()];
  km.last_censored = event[order.back()] == 0;
  std::size_t at_risk = time.size();
  double s = 1.0;
  double greenwood = 0.0;  // sum d / (Y (Y - d))
  std::size_t i = 0;
  while (i < order.size()) {
    const double t = time[order[i]];
    std::size_t d = 0;
    std::size_t c = 0;
    std::size_t j = i;
    for (; j < order.size() && time[order[j]] == t; ++j) {
      (event[order[j]] ? d : c) += 1;
    }
    km.events += d;
    km.censored += c;
    KmPoint p;
    p.t = t;
    p.at_risk = at_risk;
    p.events = d;
    p.censored = c;
    if (d > 0) {
      const auto y = static_cast<double>(at_risk);
      const auto dd = static_cast<double>(d);
      s *= 1.0 - dd / y;  // Kaplan & Meier (1958): product of (1 - d_i / Y_i)
      if (at_risk > d) {
        greenwood += dd / (y * (y - dd));
      }
    }
    p.survival = s;
    if (s > 0.0 && s < 1.0) {
      // log(-log) band: S^exp(+-z sigma), sigma = sqrt(greenwood) / |log S|.
      const double sigma = std::sqrt(greenwood) / std::abs(std::log(s));
      p.lo = std::pow(s, std::exp(z * sigma));
      p.hi = std::pow(s, std::exp(-z * sigma));
    } else {
      p.lo = p.hi = s;
    }
    km.curve.push_back(p);
    at_risk -= j - i;
    i = j;
  }

  // Restricted mean: integral of the step function S from 0 to tau, and for its variance
  // A_i = integral of S from t_i to tau at each event time (Klein & Moeschberger eq. 4.5.2).
  const std::size_t m = km.curve.size();
  std::vector<double> tail(m + 1, 0.0);  // tail[k] = integral of S from curve[k].t to tau
  for (std::size_t k = m; k-- > 0;) {
    const double next = k + 1 < m ? km.curve[k + 1].t : km.tau;
    tail[k] = tail[k + 1] + km.curve[k].survival * (next - km.curve[k].t);
  }
  km.mean = (m > 0 ? km.curve[0].t : km.tau) + (m > 0 ? tail[0] : 0.0);
  double var = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const auto& p = km.curve[k];
    if (p.at_risk > p.events) {
      const auto y = static_cast<double>(p.at_risk);
      const auto dd = static_cast<double>(p.events);
      var += tail[k] * tail[k] * dd / (y * (y - dd));
    }
  }
  km.mean_se = std::sqrt(var);
  km.mean_lo = km.mean - z * km.mean_se;
  km.mean_hi = km.mean + z * km.mean_se;

  // Median and the Brookmeyer-Crowley interval: the times where |S - 1/2| <= z se(S).
  double g = 0.0;
  for (const auto& p : km.curve) {
    if (p.at_risk > p.events) {
      const auto y = static_cast<double>(p.at_risk);
      const auto dd = static_cast<double>(p.events);
      g += dd / (y * (y - dd));
    }
    const double se = p.survival * std::sqrt(g);
    if (std::isnan(km.median) && p.survival <= 0.5) {
      km.median = p.t;
    }
    if (std::isnan(km.median_lo) && p.survival - 0.5 <= z * se) {
      km.median_lo = p.t;
    }
    if (std::isnan(km.median_hi) && 0.5 - p.survival > z * se) {
      km.median_hi = p.t;
    }
  }
  return km;
}

std::size_t mser_truncation(std::span<const double> series, std::size_t batch) {
  if (batch == 0) {
    batch = 1;
  }
  const std::size_t m = series.size() / batch;
  if (m < 2) {
    return 0;
  }
  std::vector<double> z(m, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t k = 0; k < batch; ++k) {
      z[i] += series[i * batch + k];
    }
    z[i] /= static_cast<double>(batch);
  }
  // Suffix sums of Z and Z^2 give each candidate's sum of squares in O(1).
  std::vector<double> s1(m + 1, 0.0);
  std::vector<double> s2(m + 1, 0.0);
  for (std::size_t i = m; i-- > 0;) {
    s1[i] = s1[i + 1] + z[i];
    s2[i] = s2[i + 1] + z[i] * z[i];
  }
  std::size_t best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= m / 2; ++d) {
    const auto k = static_cast<double>(m - d);
    const double ss = std::max(0.0, s2[d] - s1[d] * s1[d] / k);
    const double value = ss / (k * k);
    if (value < best_value) {
      best_value = value;
      best = d;
    }
  }
  return best;
}

}  // namespace wurster::analysis
