#include "wurster/drying/transfer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wurster/drying/drying_models.hpp"

namespace wurster::drying {

double nusselt_ranz_marshall(double reynolds, double prandtl, double coefficient) {
  // docs/models/drying.md, Ranz-Marshall.
  return 2.0 + coefficient * std::sqrt(std::max(reynolds, 0.0)) * std::cbrt(prandtl);
}

double nusselt_gunn(double gas_fraction, double reynolds, double prandtl) {
  // docs/models/drying.md, Gunn (Gunn 1978, eq. as in CFDEM heatTransferGunn.C / MFiX calc_gama.f).
  const double e = std::clamp(gas_fraction, 0.35, 1.0);
  const double re = std::max(reynolds, 0.0);
  const double pr3 = std::cbrt(prandtl);
  return (7.0 - 10.0 * e + 5.0 * e * e) * (1.0 + 0.7 * std::pow(re, 0.2) * pr3) +
         (1.33 - 2.4 * e + 1.2 * e * e) * std::pow(re, 0.7) * pr3;
}

TransferCorrelation transfer_correlation_by_name(std::string_view name) {
  // The names registered in drying_models.hpp (transfer_correlation_infos()), in its order.
  if (name == "gunn") return TransferCorrelation::kGunn;
  if (name == "ranz_marshall") return TransferCorrelation::kRanzMarshall;
  throw std::invalid_argument("unknown transfer correlation '" + std::string(name) +
                              "'; valid: " + model_names(transfer_correlation_infos()));
}

double transfer_number(TransferCorrelation c, double gas_fraction, double reynolds,
                       double prandtl_or_schmidt, double rm_coefficient) {
  return c == TransferCorrelation::kGunn
             ? nusselt_gunn(gas_fraction, reynolds, prandtl_or_schmidt)
             : nusselt_ranz_marshall(reynolds, prandtl_or_schmidt, rm_coefficient);
}

}  // namespace wurster::drying
