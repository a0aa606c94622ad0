#include "wurster/cfd/standalone.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>

#include "wurster/cfd/cfd_node.hpp"
#include "wurster/cfd/hypre_pressure.hpp"
#include "wurster/io/grid_writer.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::cfd {
namespace {

void write_frame(io::GridWriter& w, const v1::GasFields& f, double t, std::uint64_t step) {
  w.write(
      t, step,
      {std::span<const double>(f.velocity().data(), static_cast<std::size_t>(f.velocity_size())),
       std::span<const double>(f.pressure_gradient().data(),
                               static_cast<std::size_t>(f.pressure_gradient_size())),
       std::span<const double>(f.temperature().data(),
                               static_cast<std::size_t>(f.temperature_size())),
       std::span<const double>(f.vapour_fraction().data(),
                               static_cast<std::size_t>(f.vapour_fraction_size()))});
}

}  // namespace

int run_standalone(const std::string& config_path, const std::string& out_dir,
                   const std::vector<std::string>& overrides) {
  try {
    const auto cfg = runconfig::load_run_config(config_path, overrides);
    // Under mpirun every rank advances the whole grid alike and only the pressure solve is
    // divided (docs/parallel-cfd.md); rank 0 alone writes and reports.
    const RankInfo ranks = rank_info();
    const bool lead = ranks.rank == 0;
    auto backend = make_backend(cfg);
    auto fields = backend->init(cfg);
    const auto& grid = fields.grid();
    std::array<std::size_t, 3> cells{};
    std::array<double, 3> lower{};
    std::array<double, 3> spacing{};
    std::size_t ncell = 1;
    for (int d = 0; d < 3; ++d) {
      cells[d] = grid.cells(d);
      lower[d] = grid.lower(d);
      spacing[d] = (grid.upper(d) - grid.lower(d)) / static_cast<double>(grid.cells(d));
      ncell *= cells[d];
    }
    if (lead && ranks.size > 1) {
      std::cerr << "cfd-node: " << ranks.size << " ranks, pressure by hypre\n";
    }
    std::optional<io::GridWriter> writer;
    if (lead) {
      std::filesystem::create_directories(out_dir);
      writer.emplace(
          out_dir, "gas", cells, lower, spacing,
          std::vector<io::GridField>{
              {"velocity", "m/s", "interstitial gas velocity", 3},
              {"pressure_gradient", "Pa/m", "gas pressure gradient (hydrostatic included)", 3},
              {"temperature", "K", "gas temperature", 1},
              {"vapour_fraction", "", "vapour mass fraction", 1}},
          [&] {  // the solid cells the backend reported, as the gas output's /blocked mask
            std::vector<std::uint8_t> b(fields.solid_cell_size() > 0 ? ncell : 0, 0);
            for (const std::uint32_t c : fields.solid_cell()) b[c] = 1;
            return b;
          }());
    }
    const double end = cfg.get_double("run.end_time");
    const double dt = cfg.get_double("run.coupling_dt");
    const double out_dt = cfg.get_double("run.output_interval");
    if (writer) write_frame(*writer, fields, 0.0, 0);
    v1::CfdAdvance req;
    req.set_dt(dt);
    *req.mutable_grid() = grid;
    req.mutable_gas_fraction()->Resize(static_cast<int>(ncell), 1.0);
    req.mutable_drag_implicit()->Resize(static_cast<int>(ncell), 0.0);
    req.mutable_drag_explicit()->Resize(static_cast<int>(3 * ncell), 0.0);
    const auto steps = static_cast<std::uint64_t>(std::llround(end / dt));
    double next_out = out_dt;
    for (std::uint64_t s = 1; s <= steps; ++s) {
      fields = backend->advance(req);
      const double t = static_cast<double>(s) * dt;
      if ((t >= next_out - 1e-9 * dt || s == steps) && writer) {
        write_frame(*writer, fields, t, s);
        next_out += out_dt;
        std::cerr << "cfd-node: t = " << t << " s\n";
        // The pressure-drop, screen, flow-split and tube-flow diagnostics at every output
        // time, so the approach to a steady state can be read from the log.
        std::istringstream sum(backend->summary(
            {Diagnostic::Topic::kPressureDrop, Diagnostic::Topic::kDistributorSplit,
             Diagnostic::Topic::kScreen, Diagnostic::Topic::kTubeFlow}));
        for (std::string line; std::getline(sum, line);) {
          std::cerr << "  t = " << t << " s " << line << "\n";
        }
      }
    }
    if (writer) {
      writer->close();
      std::cout << backend->summary();
      std::cout << "cfd-node: wrote " << writer->h5_path() << "\n";
    }
    return node::kExitOk;
  } catch (const config::ConfigError& e) {
    std::cerr << "cfd-node: " << e.what() << "\n";
    return node::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "cfd-node: " << e.what() << "\n";
    return node::kExitFailure;
  }
}

}  // namespace wurster::cfd
