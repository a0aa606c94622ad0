#pragma once
// drying-node without a coupler: the pellets of dem.insertion.lattice, fixed in place, in the
// gas of cfd.prescribed (temperature, vapour_fraction; the gas velocity is the slip
// velocity), sprayed by the cone of drying.spray, with drying.model film, for run.end_time in
// steps of run.coupling_dt.

#include <string>
#include <vector>

namespace wurster::drying {

/// Runs CONFIG standalone into output_dir (created): drying.csv, one row per pellet every
/// run.output_interval (and at the start and the end), with `overrides` ("KEY=VALUE", the
/// command line's --set) applied after the file. The solvent and energy balances go to
/// stderr. Returns a process exit code (0 done, 1 failure, 2 config error).
int run_standalone(const std::string& config_path, const std::string& output_dir,
                   const std::vector<std::string>& overrides = {});

}  // namespace wurster::drying
