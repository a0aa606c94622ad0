// Throughput of TriangleMesh::nearest()/contacts() on a generated ~10k-triangle sphere
// (radius 50 mm), queries within +-2 mm of the surface with a 1 mm range (a pellet radius
// plus skin), and unbounded nearest() from anywhere in the box. Prints queries per second.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "wurster/geometry/mesh.hpp"

using wurster::geometry::Triangle;
using wurster::geometry::TriangleMesh;

namespace {

std::vector<Triangle> uv_sphere(double r, int n_lat, int n_lon) {
  auto p = [&](int i, int j) {
    // Exact poles, so that the fan around each welds into one vertex (a closed mesh).
    if (i == 0) return Eigen::Vector3d(0.0, 0.0, r);
    if (i == n_lat) return Eigen::Vector3d(0.0, 0.0, -r);
    const double th = std::numbers::pi * i / n_lat;
    const double ph = 2.0 * std::numbers::pi * j / n_lon;
    return Eigen::Vector3d(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph),
                           r * std::cos(th));
  };
  std::vector<Triangle> t;
  for (int i = 0; i < n_lat; ++i) {
    for (int j = 0; j < n_lon; ++j) {
      const int jn = (j + 1) % n_lon;
      if (i > 0) t.push_back({p(i, j), p(i + 1, j), p(i, jn)});
      if (i + 1 < n_lat) t.push_back({p(i, jn), p(i + 1, j), p(i + 1, jn)});
    }
  }
  return t;
}

template <class F>
double rate(int n, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  return n / dt.count();
}

}  // namespace

int main() {
  const TriangleMesh mesh("sphere", uv_sphere(0.05, 71, 71));
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> shell(0.048, 0.052);
  std::uniform_real_distribution<double> box(-0.06, 0.06);
  const int n = 200000;
  std::vector<Eigen::Vector3d> near(n), far(n);
  for (int i = 0; i < n; ++i) {
    near[static_cast<std::size_t>(i)] =
        Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * shell(rng);
    far[static_cast<std::size_t>(i)] = Eigen::Vector3d(box(rng), box(rng), box(rng));
  }
  std::size_t hits = 0;
  std::vector<wurster::geometry::SurfaceContact> out;
  const double r_near = rate(n, [&] {
    for (const auto& x : near) hits += mesh.nearest(x, 1e-3).has_value() ? 1U : 0U;
  });
  const double r_contacts = rate(n, [&] {
    for (const auto& x : near) {
      out.clear();
      hits += mesh.contacts(x, 1e-3, out);
    }
  });
  const double r_far = rate(n, [&] {
    for (const auto& x : far) hits += mesh.nearest(x, 1e300).has_value() ? 1U : 0U;
  });
  // Baseline: a range covering the whole mesh visits every triangle (what nearest()
  // would cost without the tree), on fewer points.
  const int n_all = 2000;
  const double r_all = rate(n_all, [&] {
    for (int i = 0; i < n_all; ++i) {
      out.clear();
      hits += mesh.contacts(near[static_cast<std::size_t>(i)], 1.0, out);
    }
  });
  std::printf("mesh: %zu triangles, %zu vertices, %zu edges, closed %s\n", mesh.triangle_count(),
              mesh.vertex_count(), mesh.edge_count(), mesh.closed() ? "yes" : "no");
  std::printf("nearest(x, 1 mm), x within 2 mm of the surface: %.3g queries/s\n", r_near);
  std::printf("contacts(x, 1 mm), same points:                 %.3g queries/s\n", r_contacts);
  std::printf("nearest(x, unbounded), x anywhere in the box:   %.3g queries/s\n", r_far);
  std::printf("every triangle visited (contacts, 1 m range):    %.3g queries/s\n", r_all);
  std::printf("(checksum %zu)\n", hits);
  return 0;
}
