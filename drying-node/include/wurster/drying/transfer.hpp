#pragma once
// Heat and mass transfer correlations for a sphere in a gas (docs/models/drying.md, Gunn and
// Ranz-Marshall). The Sherwood number is the Nusselt correlation with the Schmidt number in place
// of the Prandtl number (heat and mass transfer analogy), so each correlation is one function of
// (Re, Pr or Sc[, eps]).

#include <string>
#include <string_view>

namespace wurster::drying {

/// Ranz-Marshall (1952): Nu = 2 + c Re^(1/2) Pr^(1/3), c = 0.6 (docs/models/drying.md,
/// Ranz-Marshall; CFDEM allows 0.6-1.8). Re is whatever the caller passes (the coupler sends Re_s).
[[nodiscard]] double nusselt_ranz_marshall(double reynolds, double prandtl,
                                           double coefficient = 0.6);

/// Gunn (1978, Int. J. Heat Mass Transfer 21:467), docs/models/drying.md, Gunn, with Re_s = eps rho
/// d w/mu:
///   Nu = (7 - 10 eps + 5 eps^2)(1 + 0.7 Re^0.2 Pr^(1/3)) + (1.33 - 2.4 eps + 1.2 eps^2) Re^0.7
///   Pr^(1/3)
/// Valid for 0.35 <= eps <= 1; eps is clamped to that range (a denser cell means the
/// coupling grid resolved the bed poorly, not a packing the correlation knows). At eps = 1
/// and Re = 0 it gives Nu = 2, the conduction limit.
[[nodiscard]] double nusselt_gunn(double gas_fraction, double reynolds, double prandtl);

/// Which correlation gives Nu and Sh.
enum class TransferCorrelation { kGunn, kRanzMarshall };

/// "gunn" or "ranz_marshall"; std::invalid_argument naming the valid ones otherwise.
[[nodiscard]] TransferCorrelation transfer_correlation_by_name(std::string_view name);

/// Nu (pass Pr) or Sh (pass Sc) by the chosen correlation; rm_coefficient only for
/// Ranz-Marshall.
[[nodiscard]] double transfer_number(TransferCorrelation c, double gas_fraction, double reynolds,
                                     double prandtl_or_schmidt, double rm_coefficient = 0.6);

}  // namespace wurster::drying
