#pragma once
// Particle-to-grid mapping methods, registered by name (coupling.mapping) like the drag laws:
// each method is one file in libs/exchange/src/mappings/ that returns its entry (name, doc,
// parameter block, the function that maps a range of particles), listed in
// register_builtin_mappings (libs/exchange/src/mapping_registry.cpp), with its regression entry
// in libs/exchange/tests/mapping_tests.cpp. The config schema (libs/runconfig) builds the
// coupling.mapping choices and the coupling.<method>.<parameter> keys from this table.
//
// A method gives each particle a list of (cell, weight) shares, repeats allowed and not
// normalised; the common driver (libs/exchange/src/mapping_rows.hpp) merges repeated cells and
// normalises the weights to sum to 1, so solid volume and drag momentum are conserved by
// every method. The driver is a template over the method: its per-particle function is
// inlined into the loop, and the registry's function pointer is called once per chunk of
// particles, not per particle.

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "wurster/coupler/coupling_grid.hpp"

namespace wurster::coupler {

struct ParticleView;

/// One parameter of a mapping method: config key coupling.<method>.<name>.
struct MappingParam {
  std::string name;                                      ///< key inside the method's block
  double default_value = 0;                              ///< default
  std::string unit;                                      ///< SI unit, "" if dimensionless
  std::string doc;                                       ///< one line
  double min = 0;                                        ///< inclusive lower bound
  double max = std::numeric_limits<double>::infinity();  ///< inclusive upper bound
  bool integer = false;                                  ///< an integer (config type int)
};

/// Parameter values by name.
using MappingParams = std::map<std::string, double>;

/// The rows of a contiguous range of particles: particle k of the range owns the next
/// length[k] entries of cell/weight (weights normalised, cells ascending, each once).
struct MappingRows {
  std::vector<std::size_t> length, cell;
  std::vector<double> weight;
};

/// A registered method.
struct MappingMethod {
  /// Appends the rows of particles [begin, end) to `out`; returns the first particle of the
  /// range whose centre is outside the grid (its row and later ones are not written), or
  /// `end`. `params` holds every declared parameter.
  using MapRange = std::size_t (*)(const CouplingGrid& grid, const ParticleView& p,
                                   const MappingParams& params, std::size_t begin, std::size_t end,
                                   MappingRows& out);
  std::string name;                  ///< registered name (coupling.mapping)
  std::string doc;                   ///< one line, with the method's source
  std::vector<MappingParam> params;  ///< its parameter block
  MapRange map_range = nullptr;      ///< the rows of a range of particles
  /// Every row is the particle's own cell with weight 1 (pcm): map_particles then fills
  /// the rows in one parallel pass without map_range (the same rows).
  bool home_cell_only = false;
};

/// Name-to-method table, filled by register_builtin_mappings().
class MappingRegistry {
 public:
  /// Adds a method; an empty name, a missing map_range or a duplicate name is a bug
  /// (std::logic_error).
  void add(MappingMethod method);
  /// All methods in order of registration.
  [[nodiscard]] const std::vector<MappingMethod>& entries() const { return entries_; }
  /// Method by name, or nullptr.
  [[nodiscard]] const MappingMethod* find(const std::string& name) const;
  /// Comma-separated names (for messages).
  [[nodiscard]] std::string names() const;

 private:
  std::vector<MappingMethod> entries_;
};

/// Registers every built-in method (pcm first).
void register_builtin_mappings(MappingRegistry& registry);

/// The built-in methods (one table for the coupler and the config schema).
[[nodiscard]] const MappingRegistry& builtin_mappings();

}  // namespace wurster::coupler
