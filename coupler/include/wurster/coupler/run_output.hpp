#pragma once
// The run's output: a frame (particles.h5 with the drying columns, gas.h5 with the mapped
// gas fraction) and a row of each CSV (balances.csv, coating.csv, exchange.csv) per output
// interval; gas.h5 only every run.output.gas_interval when that is set. A file that cannot be
// written stops the run with a RunFailure naming the file, the frame and the step (the disk when it
// is full), not an HDF5 error stack.

#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/coupling_grid.hpp"
#include "wurster/coupler/exchange.hpp"
#include "wurster/coupler/run_balances.hpp"
#include "wurster/io/grid_writer.hpp"
#include "wurster/io/particle_writer.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

/// What one frame shows: the state at the end of a coupling step.
struct FrameState {
  double time = 0;
  std::uint64_t step = 0;
  const v1::ParticleState& particles;
  const v1::GasFields& gas;
  const v1::DryingState& drying;
  std::span<const double> gas_fraction;  ///< of the last mapping
  const MomentumExchange& third_law;     ///< of the last mapping whose sums were computed
};

/// Where the outputs stood at a checkpoint (restart).
struct OutputMarks {
  std::uint64_t frames = 0, particle_frames = 0, gas_frames = 0;
  std::uint64_t exchange_bytes = 0, balances_bytes = 0, coating_bytes = 0;
  std::map<std::size_t, std::pair<double, double>> coating_start;  ///< class -> (time, mean l)
};

class RunOutput {
 public:
  /// `drying`: the drying-node's DryingReport (the initial pellet temperature, the coating
  /// and the balances' terms; empty when drying is off). `status` receives the balance
  /// warnings ("warning message=...").
  RunOutput(const config::Config& cfg, std::string run_dir, bool gas_balance,
            v1::DryingReport drying, std::function<void(const std::string&)> status);
  ~RunOutput();

  /// Opens the writers on the gas grid (cfd-node's solid cells marked in gas.h5); with
  /// `resume`, continues the files of a checkpoint, cut back to it.
  void open(const CouplingGrid& grid, std::span<const std::uint8_t> open_cells,
            const OutputMarks* resume, std::uint64_t step);

  /// One output frame, every file of it; counts it (frames()).
  void write_frame(const FrameState& s);
  /// Frames written so far, in the whole run (restarts included).
  [[nodiscard]] std::uint64_t frames() const { return frames_; }
  /// Where the outputs stand now (for a checkpoint).
  [[nodiscard]] OutputMarks marks() const;
  [[nodiscard]] RunBalances& balances() { return balances_; }
  void close();
  /// After a failure: close what can be closed; a close that fails too (the disk is still
  /// full) is reported, not thrown over the failure that matters.
  void close_quietly() noexcept;

 private:
  void write_files(const FrameState& s, const char*& file);
  void write_exchange(const FrameState& s);
  void write_coating(const FrameState& s);
  void write_gas(const FrameState& s);

  const config::Config& cfg_;
  std::string run_dir_;
  std::function<void(const std::string&)> status_;
  v1::DryingReport drying_;
  RunBalances balances_;
  std::unique_ptr<io::ParticleWriter> particles_;
  std::unique_ptr<io::GridWriter> gas_;
  const CouplingGrid* grid_ = nullptr;
  // Indices of the declared particle extras and gas fields that run.output.fields keeps.
  std::vector<std::size_t> extras_kept_, gas_kept_;
  std::unique_ptr<std::ofstream> exchange_csv_, coating_csv_;
  bool third_law_warned_ = false;  // the first frame whose drag sums differ said so
  std::map<std::size_t, std::pair<double, double>> coating_start_;  // class -> (time, mean l)
  std::uint64_t frames_ = 0;          // in the whole run (kept in checkpoints)
  std::uint64_t frames_written_ = 0;  // by this process (the balance messages' frame)
  double gas_interval_ = 0.0;         // run.output.gas_interval (0: with every frame)
  double gas_slack_ = 0.0;            // round-off allowed on a frame time, s
};

/// The message of a failed output write: the disk, the file, the frame and the step.
[[nodiscard]] std::string output_failure(const std::string& run_dir, const char* file,
                                         std::uint64_t frame, double time, std::uint64_t step,
                                         const std::string& what);

}  // namespace wurster::coupler
