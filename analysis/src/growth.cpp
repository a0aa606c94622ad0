#include "wurster/analysis/growth.hpp"

#include <cmath>
#include <limits>

namespace wurster::analysis {

double growth_rate_model(double spray_time, double cycle_time, double entrance_distance) {
  if (!(spray_time >= 0.0) || !(cycle_time > 0.0) || !(entrance_distance > 0.0)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return spray_time / cycle_time / (entrance_distance * entrance_distance * entrance_distance);
}

void compute_ratios(GrowthResult& r) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.ratio_model.clear();
  r.ratio_pass_weighted.clear();
  r.ratio_measured.clear();
  if (r.classes.empty()) {
    return;
  }
  const ClassGrowth& base = r.classes.front();
  for (const auto& c : r.classes) {
    r.ratio_model.push_back(base.rate_model > 0.0 ? c.rate_model / base.rate_model : nan);
    r.ratio_pass_weighted.push_back(
        base.rate_pass_weighted > 0.0 ? c.rate_pass_weighted / base.rate_pass_weighted : nan);
    r.ratio_measured.push_back(c.has_measured && base.has_measured && base.measured_flux > 0.0
                                   ? c.measured_flux / base.measured_flux
                                   : nan);
  }
}

}  // namespace wurster::analysis
