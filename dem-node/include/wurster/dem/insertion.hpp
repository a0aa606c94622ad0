#pragma once
// Initial particles from size distributions: diameters drawn from a distribution until a
// target mass or count is reached, placed at random without overlaps in a region (random
// sequential addition). Reproducible from a seed on any standard library: the engine is
// std::mt19937_64 (its output sequence is fixed by the C++ standard, [rand.eng.mers]) and
// every distribution is implemented here instead of with <random>'s distributions, whose
// algorithms the standard leaves to the implementation. Eigen and std only.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace wurster::dem {

/// An insertion that cannot be done (region too small for the mass, bad distribution).
class InsertionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Random numbers with explicitly defined distributions over std::mt19937_64.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1): the top 53 bits of one engine output times 2^-53.
  double uniform();
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal by the Box-Muller transform (Box & Muller 1958, Ann. Math. Stat.
  /// 29:610): two uniforms per value, the sine partner is discarded so the sequence does
  /// not depend on call parity.
  double normal();

 private:
  std::mt19937_64 engine_;
};

/// Diameter distributions of dem.insertion.size.model.
enum class SizeModel { kMonodisperse, kMixture, kNormal, kLognormal, kTable };

/// A diameter distribution. Mixture and table: discrete diameters with mass fractions
/// (normalised here); a particle of class k is drawn with number probability
/// w_k / d_k^3 / sum_j (w_j / d_j^3), so the expected mass fractions are w_k. Normal and
/// lognormal: by number, mean and std of the diameter itself, truncated to [min, max] by
/// rejection (the mean and std are those of the untruncated distribution).
struct SizeDistribution {
  SizeModel model = SizeModel::kMonodisperse;
  double diameter = 1.75e-3;           ///< monodisperse, m
  std::vector<double> diameters;       ///< mixture / table, m
  std::vector<double> mass_fractions;  ///< mixture / table
  double mean = 1.75e-3, std = 0.0;    ///< normal / lognormal, m
  double min = 0.0, max = 1.0;         ///< truncation, m
  /// Throws InsertionError naming the problem.
  void validate() const;
};

/// One diameter from the distribution.
[[nodiscard]] double draw_diameter(const SizeDistribution& dist, Rng& rng);
/// Diameters drawn until their total mass (density rho) reaches target_mass: the total
/// exceeds the target by less than the last particle's mass.
[[nodiscard]] std::vector<double> draw_diameters_for_mass(const SizeDistribution& dist, double rho,
                                                          double target_mass, Rng& rng);
/// `count` diameters.
[[nodiscard]] std::vector<double> draw_diameters(const SizeDistribution& dist, std::size_t count,
                                                 Rng& rng);

/// A region to fill: `fits(x, r)` says whether a sphere of radius r centred at x lies
/// wholly in it (walls included); [lower, upper] bounds the centres; `volume` is the
/// region's volume (m^3), for the capacity check; `name` is for messages.
struct FillRegion {
  std::function<bool(const Eigen::Vector3d&, double)> fits;
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();
  double volume = 0.0;
  std::string name;
};

/// An axis-aligned box region.
[[nodiscard]] FillRegion box_region(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper);

/// Largest solids fraction that random sequential addition of equal spheres reaches, 0.38
/// (saturation density 0.3841 of 3D RSA: Torquato, Uche & Stillinger 2006, Phys. Rev. E
/// 74:061308). A fill asking for more is refused before any attempt.
inline constexpr double kRsaLimit = 0.38;

/// Places spheres of the given diameters (largest first; the returned order is the
/// placement order) at uniformly random positions in the region, rejecting overlaps with
/// the spheres already placed; each sphere gets `max_attempts` tries. Throws
/// InsertionError, with the numbers, when the particle volume exceeds kRsaLimit of the
/// region volume or a sphere finds no room.
struct Placement {
  std::vector<Eigen::Vector3d> position;
  std::vector<double> diameter;
};
[[nodiscard]] Placement place_random(std::vector<double> diameters, const FillRegion& region,
                                     Rng& rng, std::uint64_t max_attempts);

/// Parses a comma-separated list of positive numbers (throws InsertionError naming `what`).
[[nodiscard]] std::vector<double> parse_number_list(const std::string& text,
                                                    const std::string& what);

}  // namespace wurster::dem
