#pragma once
// Coupling schemes, registered by name (run.scheme) like the drag laws: how one coupling
// step advances the DEM and the gas and which mapping of the particles the gas sees. The
// run loop (coupler.cpp) does what every scheme shares: the exchange at the start of the
// step, the drying-node, the output, the checkpoints. Adding a scheme: one file with its
// class and entry, and its line in register_builtin_schemes (coupling_scheme.cpp).

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wurster/coupler/cfd_link.hpp"
#include "wurster/coupler/dem_link.hpp"
#include "wurster/coupler/exchange_step.hpp"
#include "wurster/coupler/session.hpp"
#include "wurster/coupler/timings.hpp"

namespace wurster::coupler {

/// What a scheme works with in one coupling step.
struct StepIo {
  RunSession& session;
  DemLink& dem;  ///< sends each DEM rank its forces, merges the ranks' replies
  CfdLink& cfd;  ///< sends each gas rank its cells, puts the ranks' gas together
  ExchangeStep& exchange;
  Timings& timings;
  const std::atomic<bool>& stop;
  std::uint64_t step = 0;
  /// The particles at the start of the step (dem-node's last state; a reply with
  /// properties_unchanged takes their ids, diameters and densities: take_particle_state).
  v1::ParticleState& particles;
  const ParticleView& pv;      ///< of `particles`
  const GasView& gv;           ///< the gas at the start of the step
  const ParticleTerms& terms;  ///< of the exchange at the start of the step (K_p)
  bool frame_follows = false;  ///< an output frame is written after this step
  /// The CfdAdvance for the cells of a mapping of particles `pv` (the heat exchange, when
  /// on, is mapped on it too).
  std::function<v1::Envelope(const ParticleView& pv, const Mapped& m)> gas_request;
};

/// What a scheme's step returns.
struct StepReplies {
  v1::Envelope dem;  ///< particle_state at the end of the step (properties completed)
  v1::Envelope cfd;  ///< gas_fields at the end of the step
  /// The mapping whose cells the gas saw (its gas fraction goes to the output; its
  /// third-law sums when computed). Its weights may have been moved into the cache.
  Mapped sent;
};

class CouplingScheme {
 public:
  virtual ~CouplingScheme() = default;
  /// Whether the exchange at the start of the step computes the cell terms: the gas sees
  /// the particles where they were at the start of the step.
  [[nodiscard]] virtual bool gas_sees_start() const = 0;
  /// Sends `dem_request` (the forces of `start`) and advances the DEM and the gas.
  virtual StepReplies advance(StepIo& io, v1::Envelope dem_request, Mapped start) = 0;
};

/// Completes the ParticleState of a DEM reply (complete_state against io.particles);
/// returns whether its properties were carried over from io.particles.
bool take_particle_state(StepIo& io, v1::Envelope& dem_reply);

class SchemeRegistry {
 public:
  using Factory = std::unique_ptr<CouplingScheme> (*)();
  struct Entry {
    std::string name;  ///< run.scheme value
    std::string doc;   ///< one paragraph: the order of a step and what the gas sees
    Factory factory = nullptr;
  };
  /// Adds a scheme; a duplicate name is a bug (std::logic_error).
  void add(Entry entry);
  /// Builds a scheme; an unknown name throws std::invalid_argument listing the names.
  [[nodiscard]] std::unique_ptr<CouplingScheme> create(const std::string& name) const;
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  [[nodiscard]] const Entry* find(const std::string& name) const;
  /// Comma-separated list of names (for messages).
  [[nodiscard]] std::string names() const;

 private:
  std::vector<Entry> entries_;
};

/// The entries of the built-in schemes, each in its own file.
SchemeRegistry::Entry sequential_scheme();
SchemeRegistry::Entry parallel_scheme();

/// Registers every built-in scheme (sequential first).
void register_builtin_schemes(SchemeRegistry& registry);

}  // namespace wurster::coupler
