#include "wurster/cfd/standalone.hpp"

#include <sys/resource.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>

#include "wurster/cfd/cfd_node.hpp"
#include "wurster/cfd/fv_backend.hpp"
#include "wurster/cfd/hypre_pressure.hpp"
#include "wurster/cfd/slab_halo.hpp"
#include "wurster/io/grid_writer.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::cfd {
namespace {

// A field of GasFields with `per_cell` values per cell, of the whole grid: on slabs the
// owned planes of every rank gathered on rank 0 (empty elsewhere).
std::vector<double> whole(const google::protobuf::RepeatedField<double>& f, std::size_t per_cell,
                          const std::array<std::size_t, 3>& cells, SlabComm* slabs) {
  if (slabs == nullptr) return {f.begin(), f.end()};
  return slabs->gather(f.data(), per_cell * cells[0] * cells[1]);
}

void write_frame(io::GridWriter* w, const v1::GasFields& f, double t, std::uint64_t step,
                 const std::array<std::size_t, 3>& cells, SlabComm* slabs) {
  const auto u = whole(f.velocity(), 3, cells, slabs);
  const auto gp = whole(f.pressure_gradient(), 3, cells, slabs);
  const auto temp = whole(f.temperature(), 1, cells, slabs);
  const auto y = whole(f.vapour_fraction(), 1, cells, slabs);
  if (w != nullptr) w->write(t, step, {u, gp, temp, y});
}

// The solid cells the backend reported, as the gas output's /blocked mask (the whole grid on
// rank 0; empty when there are none).
std::vector<std::uint8_t> blocked_mask(const v1::GasFields& f, std::size_t held,
                                       const std::array<std::size_t, 3>& cells, SlabComm* slabs) {
  double any = f.solid_cell_size() > 0 ? 1.0 : 0.0;
  if (slabs != nullptr) slabs->max(std::span<double>(&any, 1));
  if (any == 0.0) return {};
  std::vector<double> solid(held, 0.0);
  for (const std::uint32_t c : f.solid_cell()) solid[c] = 1.0;
  const auto all = slabs != nullptr ? slabs->gather(solid.data(), cells[0] * cells[1]) : solid;
  return {all.begin(), all.end()};
}

}  // namespace

int run_standalone(const std::string& config_path, const std::string& out_dir,
                   const std::vector<std::string>& overrides) {
  try {
    const auto cfg = runconfig::load_run_config(config_path, overrides);
    // Under mpirun each rank holds its slab of the grid and runs the substep on it
    // (docs/parallel-cfd.md, stage 2); rank 0 gathers, writes and reports.
    const RankInfo ranks = rank_info();
    const bool lead = ranks.rank == 0;
    auto backend = make_backend(cfg);
    std::unique_ptr<parallel::Communicator> comm;
    std::shared_ptr<SlabComm> slabs;
    if (ranks.size > 1) {
      auto* fv = dynamic_cast<FvBackend*>(backend.get());
      if (fv == nullptr) {
        throw config::ConfigError("cfd.backend: " + cfg.get_string("cfd.backend") +
                                  " runs as one process; only fv divides its grid over "
                                  "mpirun ranks (docs/parallel-cfd.md)");
      }
      comm = parallel::make_communicator();
      slabs = std::make_shared<CommunicatorSlabs>(*comm,
                                                  static_cast<int>(cfg.get_int3("grid.cells")[2]));
      fv->divide_into_slabs(slabs);
    }
    auto fields = backend->init(cfg);
    const auto& grid = fields.grid();
    std::array<std::size_t, 3> cells{};
    std::array<double, 3> lower{};
    std::array<double, 3> spacing{};
    for (int d = 0; d < 3; ++d) {
      cells[d] = grid.cells(d);
      lower[d] = grid.lower(d);
      spacing[d] = (grid.upper(d) - grid.lower(d)) / static_cast<double>(grid.cells(d));
    }
    // The cells this process holds: its slab's planes, or the whole grid.
    const std::size_t held =
        cells[0] * cells[1] *
        (slabs ? static_cast<std::size_t>(slabs->window().planes()) : cells[2]);
    if (lead && ranks.size > 1) {
      std::cerr << "cfd-node: " << ranks.size << " ranks, pressure by hypre, z-slabs of "
                << cells[2] << " planes\n";
    }
    const auto mask = blocked_mask(fields, held, cells, slabs.get());
    std::optional<io::GridWriter> writer;
    if (lead) {
      std::filesystem::create_directories(out_dir);
      writer.emplace(out_dir, "gas", cells, lower, spacing,
                     std::vector<io::GridField>{{"velocity", "m/s", "interstitial gas velocity", 3},
                                                {"pressure_gradient", "Pa/m",
                                                 "gas pressure gradient (hydrostatic included)", 3},
                                                {"temperature", "K", "gas temperature", 1},
                                                {"vapour_fraction", "", "vapour mass fraction", 1}},
                     mask);
    }
    io::GridWriter* const out = writer ? &*writer : nullptr;
    const double end = cfg.get_double("run.end_time");
    const double dt = cfg.get_double("run.coupling_dt");
    const double out_dt = cfg.get_double("run.output_interval");
    write_frame(out, fields, 0.0, 0, cells, slabs.get());
    v1::CfdAdvance req;
    req.set_dt(dt);
    *req.mutable_grid() = grid;
    req.mutable_gas_fraction()->Resize(static_cast<int>(held), 1.0);
    req.mutable_drag_implicit()->Resize(static_cast<int>(held), 0.0);
    req.mutable_drag_explicit()->Resize(static_cast<int>(3 * held), 0.0);
    const auto steps = static_cast<std::uint64_t>(std::llround(end / dt));
    double next_out = out_dt;
    for (std::uint64_t s = 1; s <= steps; ++s) {
      fields = backend->advance(req);
      const double t = static_cast<double>(s) * dt;
      if (t >= next_out - 1e-9 * dt || s == steps) {
        write_frame(out, fields, t, s, cells, slabs.get());
        next_out += out_dt;
        // The pressure-drop, screen, flow-split and tube-flow diagnostics at every output
        // time, so the approach to a steady state can be read from the log (every rank
        // takes part: on slabs they are sums over the ranks).
        std::istringstream sum(backend->summary(
            {Diagnostic::Topic::kPressureDrop, Diagnostic::Topic::kDistributorSplit,
             Diagnostic::Topic::kScreen, Diagnostic::Topic::kTubeFlow}));
        if (lead) std::cerr << "cfd-node: t = " << t << " s\n";
        for (std::string line; std::getline(sum, line) && lead;) {
          std::cerr << "  t = " << t << " s " << line << "\n";
        }
      }
    }
    const std::string summary = backend->summary();
    if (slabs) {
      // What each rank held (its memory follows its planes), one whole line per rank.
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      const SlabWindow& w = slabs->window();
      std::ostringstream line;
      line << "cfd-node: rank " << ranks.rank << " of " << ranks.size << ": planes [" << w.own.z0
           << ", " << w.own.z1 << ") of " << w.n_z << ", held [" << w.lo << ", " << w.hi
           << "), peak resident memory " << static_cast<double>(ru.ru_maxrss) / 1024.0 << " MiB\n";
      std::cerr << line.str() << std::flush;
    }
    if (writer) {
      writer->close();
      std::cout << summary;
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
