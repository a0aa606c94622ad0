#pragma once
// The common driver of the mapping methods (mapping_registry.hpp): a method's file defines
// a class with a constructor (grid, params) that reads its parameters once, and
//   void operator()(const ParticleView& p, std::size_t i, const Eigen::Vector3d& x,
//                   std::size_t home, Shares& shares)
// appending particle i's (cell, weight) shares (x: its centre, home: the cell holding it);
// its entry's map_range is &map_range<ThatClass>. The per-particle call is inlined here.
#include <cstddef>
#include <utility>
#include <vector>

#include "particle_centre.hpp"
#include "wurster/coupler/exchange.hpp"
#include "wurster/coupler/mapping_registry.hpp"

namespace wurster::coupler::detail {

/// One particle's shares before merging: (cell, weight), repeats allowed.
using Shares = std::vector<std::pair<std::size_t, double>>;

/// Appends the row of `shares` to `out`: repeated cells merged (ascending), each weight
/// divided by the sum of all (sorts `shares`).
void append_row(Shares& shares, MappingRows& out);

/// MappingMethod::map_range of method class `Method`.
template <class Method>
std::size_t map_range(const CouplingGrid& grid, const ParticleView& p, const MappingParams& params,
                      std::size_t begin, std::size_t end, MappingRows& out) {
  Method method(grid, params);
  Shares shares;
  for (std::size_t i = begin; i < end; ++i) {
    const Eigen::Vector3d x = centre(p, i);
    const auto home = grid.cell_of(x);
    if (!home) return i;
    shares.clear();
    method(p, i, x, *home, shares);
    append_row(shares, out);
  }
  return end;
}

}  // namespace wurster::coupler::detail
