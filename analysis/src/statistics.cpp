#include "wurster/analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace wurster::analysis {
namespace {

// Uniform index in [0, k) from 64 random bits (multiply-shift: exact for k < 2^32 and
// independent of the standard library's distribution implementations).
std::size_t draw(std::mt19937_64& rng, std::size_t k) {
  const std::uint64_t hi32 = rng() >> 32;
  return static_cast<std::size_t>((hi32 * static_cast<std::uint64_t>(k)) >> 32);
}

}  // namespace

double quantile_sorted(std::span<const double> sorted, double q) {
  if (sorted.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) {
    return sorted.back();
  }
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

namespace {

// Everything but the intervals.
Summary describe(std::span<const double> values) {
  Summary s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.n = values.size();
  s.mean = s.std = s.rsd = s.median = s.min = s.max = nan;
  s.mean_lo = s.mean_hi = s.std_lo = s.std_hi = s.rsd_lo = s.rsd_hi = nan;
  if (values.empty()) {
    return s;
  }
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.median = quantile_sorted(sorted, 0.5);
  double sum = 0.0;
  for (double v : values) {
    sum += v;
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  double ss = 0.0;
  for (double v : values) {
    ss += (v - s.mean) * (v - s.mean);
  }
  s.std = values.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  s.rsd = s.mean != 0.0 ? s.std / s.mean : nan;
  return s;
}

// Replicates are processed in blocks so the draw counts of a block stay in cache.
constexpr std::size_t kReplicateBlock = 32;

}  // namespace

std::vector<Summary> summarize_paired(const std::vector<std::span<const double>>& values,
                                      const std::vector<std::span<const std::uint32_t>>& clusters,
                                      const StatisticsParams& params) {
  const std::size_t nq = values.size();
  std::vector<Summary> out;
  out.reserve(nq);
  for (const auto& v : values) {
    out.push_back(describe(v));
  }

  // Union of the cluster ids, compacted.
  auto id_of = [&](std::size_t q, std::size_t i) -> std::uint32_t {
    return clusters[q].empty() ? static_cast<std::uint32_t>(i) : clusters[q][i];
  };
  std::vector<std::int64_t> slot;
  std::size_t k = 0;
  for (std::size_t q = 0; q < nq; ++q) {
    for (std::size_t i = 0; i < values[q].size(); ++i) {
      const std::uint32_t c = id_of(q, i);
      if (c >= slot.size()) {
        slot.resize(static_cast<std::size_t>(c) + 1, -1);
      }
      if (slot[c] < 0) {
        slot[c] = static_cast<std::int64_t>(k++);
      }
    }
  }
  // Per quantity and cluster: count, sum and sum of squares about the quantity's mean
  // (shifted so the replicate variances do not cancel).
  std::vector<std::vector<double>> an(nq), as(nq), as2(nq);
  std::vector<std::size_t> used(nq, 0);
  for (std::size_t q = 0; q < nq; ++q) {
    an[q].assign(k, 0.0);
    as[q].assign(k, 0.0);
    as2[q].assign(k, 0.0);
    std::vector<char> seen(k, 0);
    for (std::size_t i = 0; i < values[q].size(); ++i) {
      const auto j = static_cast<std::size_t>(slot[id_of(q, i)]);
      const double d = values[q][i] - out[q].mean;
      an[q][j] += 1.0;
      as[q][j] += d;
      as2[q][j] += d * d;
      if (!seen[j]) {
        seen[j] = 1;
        ++used[q];
      }
    }
    out[q].clusters = used[q];
  }
  const auto b = static_cast<std::size_t>(std::max(params.bootstrap_samples, 0));
  if (b == 0 || k < 2) {
    return out;
  }

  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::mt19937_64 rng(params.seed);
  std::vector<std::vector<double>> means(nq, std::vector<double>(b)),
      stds(nq, std::vector<double>(b)), rsds(nq, std::vector<double>(b));
  std::vector<double> counts(kReplicateBlock * k);
  for (std::size_t r0 = 0; r0 < b; r0 += kReplicateBlock) {
    const std::size_t nb = std::min(kReplicateBlock, b - r0);
    std::fill(counts.begin(), counts.end(), 0.0);
    for (std::size_t r = 0; r < nb; ++r) {
      double* c = counts.data() + r * k;
      for (std::size_t j = 0; j < k; ++j) {
        c[draw(rng, k)] += 1.0;
      }
    }
    for (std::size_t q = 0; q < nq; ++q) {
      if (used[q] < 2) {
        continue;
      }
      const double* pn = an[q].data();
      const double* ps = as[q].data();
      const double* ps2 = as2[q].data();
      for (std::size_t r = 0; r < nb; ++r) {
        const double* c = counts.data() + r * k;
        double rn = 0.0;
        double rs = 0.0;
        double rs2 = 0.0;
        for (std::size_t j = 0; j < k; ++j) {
          rn += c[j] * pn[j];
          rs += c[j] * ps[j];
          rs2 += c[j] * ps2[j];
        }
        const std::size_t ri = r0 + r;
        if (rn <= 0.0) {
          means[q][ri] = stds[q][ri] = rsds[q][ri] = nan;
          continue;
        }
        const double m = rs / rn;
        const double var = rn > 1.0 ? std::max(0.0, (rs2 - rn * m * m) / (rn - 1.0)) : 0.0;
        means[q][ri] = out[q].mean + m;
        stds[q][ri] = std::sqrt(var);
        rsds[q][ri] = means[q][ri] != 0.0 ? stds[q][ri] / means[q][ri] : nan;
      }
    }
  }
  const double alpha = 0.5 * (1.0 - params.confidence);
  auto interval = [&](std::vector<double>& v, double& lo, double& hi) {
    // A replicate that drew no cluster with values of this quantity has no statistic.
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
    if (v.empty()) {
      return;
    }
    std::sort(v.begin(), v.end());
    lo = quantile_sorted(v, alpha);
    hi = quantile_sorted(v, 1.0 - alpha);
  };
  for (std::size_t q = 0; q < nq; ++q) {
    if (used[q] < 2) {
      continue;
    }
    interval(means[q], out[q].mean_lo, out[q].mean_hi);
    interval(stds[q], out[q].std_lo, out[q].std_hi);
    interval(rsds[q], out[q].rsd_lo, out[q].rsd_hi);
  }
  return out;
}

Summary summarize(std::span<const double> values, std::span<const std::uint32_t> cluster,
                  const StatisticsParams& params) {
  return summarize_paired({values}, {cluster}, params).front();
}

std::uint64_t Histogram::total() const {
  std::uint64_t t = 0;
  for (auto c : counts) {
    t += c;
  }
  return t;
}

Histogram make_histogram(std::span<const double> values, int bins, double lo, double hi) {
  Histogram h;
  h.lo = lo;
  h.hi = hi > lo ? hi : lo + 1.0;
  h.counts.assign(static_cast<std::size_t>(std::max(bins, 1)), 0);
  const double scale = static_cast<double>(h.counts.size()) / (h.hi - h.lo);
  for (double v : values) {
    if (v < h.lo) {
      ++h.under;
    } else if (v > h.hi) {
      ++h.over;
    } else {
      const auto i = std::min(h.counts.size() - 1, static_cast<std::size_t>((v - h.lo) * scale));
      ++h.counts[i];
    }
  }
  return h;
}

}  // namespace wurster::analysis
