#include "wurster/coupler/cfd_link.hpp"

#include <algorithm>
#include <span>
#include <sstream>
#include <stdexcept>

#include "wurster/coupler/rank_replies.hpp"
#include "wurster/coupler/run_failure.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::coupler {

namespace {

// The name of gas rank r in messages.
std::string rank_name(std::size_t r) { return "cfd-node rank " + std::to_string(r); }

bool same_grid(const v1::GridDescriptor& a, const v1::GridDescriptor& b) {
  for (int d = 0; d < 3; ++d) {
    if (a.cells(d) != b.cells(d) || a.lower(d) != b.lower(d) || a.upper(d) != b.upper(d)) {
      return false;
    }
  }
  return true;
}

std::uint64_t values_of(std::vector<messages::CellArray>& arrays) {
  std::uint64_t n = 0;
  for (const auto& a : arrays) n += static_cast<std::uint64_t>(a.values->size());
  return n;
}

}  // namespace

void CfdLink::start(ReadyData& ready) {
  std::vector<v1::GasFields>& ranks = ready.cfd_ranks;
  if (ranks.size() > 1) {
    grid_ = ranks[0].grid();
    cells_per_plane_ = static_cast<std::uint64_t>(grid_.cells(0)) * grid_.cells(1);
    cells_ = messages::cell_count(grid_);
    std::uint32_t next = 0;  // the first plane rank r must own
    for (std::size_t r = 0; r < ranks.size(); ++r) {
      const v1::GasFields& g = ranks[r];
      std::string why;
      if (!same_grid(g.grid(), grid_)) {
        why = "its grid differs from rank 0's";
      } else if (!g.has_planes()) {
        why = "its ready.gas has no planes (each of several gas ranks owns some)";
      } else if (g.planes().first() != next) {
        why = "its planes start at z-plane " + std::to_string(g.planes().first()) +
              ", where rank " + std::to_string(r) + " must start at " + std::to_string(next) +
              " (the ranks' planes tile the grid in rank order)";
      }
      if (!why.empty()) throw RunFailure{rank_name(r), 0, why, kFailure};
      next += g.planes().count();
      planes_.push_back(g.planes());
    }
    if (next != grid_.cells(2)) {
      throw RunFailure{rank_name(ranks.size() - 1), 0,
                       "the ranks' planes end at z-plane " + std::to_string(next) +
                           " of the grid's " + std::to_string(grid_.cells(2)),
                       kFailure};
    }
    sent_bytes_.assign(ranks.size(), 0);
    received_bytes_.assign(ranks.size(), 0);
    std::vector<v1::GasFields*> pieces;
    pieces.reserve(ranks.size());
    for (auto& g : ranks) pieces.push_back(&g);
    join(pieces, 0);
    received_bytes_.assign(ranks.size(), 0);  // the traffic counts the steps only
  }
  ready.gas = std::move(ranks[0]);
  ranks.clear();
  // Solid cells as cfd-node reports them: no particle share is mapped into them.
  v1::GasFields& gas = ready.gas;
  ready.open_cells.clear();
  if (gas.solid_cell_size() > 0) {
    ready.open_cells.assign(messages::cell_count(gas.grid()), 1);
    for (const std::uint32_t c : gas.solid_cell()) ready.open_cells[c] = 0;
  }
  ready.wall_faces.assign(gas.wall_face().begin(), gas.wall_face().end());
  ready.transports_scalars = gas.transports_scalars();
  ready.inlet_temperature = gas.inlet_temperature();
  ready.inlet_vapour_fraction = gas.inlet_vapour_fraction();
  // The rest is what every step's GasFields holds.
  gas.clear_solid_cell();
  gas.clear_wall_face();
  gas.clear_transports_scalars();
  gas.clear_inlet_temperature();
  gas.clear_inlet_vapour_fraction();
}

void CfdLink::send(v1::Envelope request) {
  if (ranks() == 1) {
    session_.send(v1::ROLE_CFD, 0, std::move(request));
    return;
  }
  auto* whole = request.mutable_cfd_advance();
  // The arrays out of the request, so that each rank's copy of it holds only the rest.
  std::vector<messages::CellArray> arrays = messages::cell_arrays(*whole);
  std::vector<google::protobuf::RepeatedField<double>> held(arrays.size());
  for (std::size_t k = 0; k < arrays.size(); ++k) held[k].Swap(arrays[k].values);
  for (std::size_t k = 0; k < held.size(); ++k) {
    const auto size = static_cast<std::uint64_t>(held[k].size());
    if (size % cells_ != 0 || size / cells_ > 3) {
      throw std::logic_error("CfdLink::send: cfd_advance." + arrays[k].name + " has " +
                             std::to_string(size) + " values for " + std::to_string(cells_) +
                             " cells");
    }
  }
  for (std::uint32_t r = 0; r < ranks(); ++r) {
    v1::Envelope env = request;
    *env.mutable_cfd_advance()->mutable_planes() = planes_[r];
    const std::uint64_t first = cells_per_plane_ * planes_[r].first();
    const std::uint64_t count = cells_per_plane_ * planes_[r].count();
    for (std::size_t k = 0; k < held.size(); ++k) {
      if (held[k].empty()) continue;
      const std::uint64_t width = static_cast<std::uint64_t>(held[k].size()) / cells_;
      const std::span<double> room =
          session_.place(v1::ROLE_CFD, r, "cfd_advance." + arrays[k].name, width * count);
      std::copy_n(held[k].data() + width * first, room.size(), room.data());
      sent_bytes_[r] += sizeof(double) * room.size();
    }
    session_.send(v1::ROLE_CFD, r, std::move(env));
  }
  ++steps_sent_;
}

void CfdLink::join(std::vector<v1::GasFields*> pieces, std::uint64_t step) {
  v1::GasFields& base = *pieces[0];
  std::vector<messages::CellArray> arrays = messages::cell_arrays(base);
  // Rank 0 owns the planes from z = 0: its values are in place, the others' go after them.
  const std::uint64_t own0 = cells_per_plane_ * planes_[0].count();
  std::vector<std::uint64_t> width(arrays.size());
  for (std::size_t k = 0; k < arrays.size(); ++k) {
    const auto got = static_cast<std::uint64_t>(arrays[k].values->size());
    width[k] = got / own0;
    if (got != width[k] * own0 || width[k] > 3) {
      throw RunFailure{rank_name(0), step,
                       "gas_fields." + arrays[k].name + ": " + std::to_string(got) +
                           " values for its " + std::to_string(own0) + " cells",
                       kFailure};
    }
    received_bytes_[0] += sizeof(double) * got;
    arrays[k].values->Resize(static_cast<int>(width[k] * cells_), 0.0);
  }
  for (std::size_t r = 1; r < pieces.size(); ++r) {
    v1::GasFields& g = *pieces[r];
    const v1::PlaneRange& p = g.planes();
    if (!g.has_planes() || p.first() != planes_[r].first() || p.count() != planes_[r].count()) {
      throw RunFailure{rank_name(r), step,
                       "gas_fields.planes: not the planes [" + std::to_string(planes_[r].first()) +
                           ", +" + std::to_string(planes_[r].count()) + ") of its ready",
                       kFailure};
    }
    const std::uint64_t first = cells_per_plane_ * p.first();
    const std::uint64_t count = cells_per_plane_ * p.count();
    std::vector<messages::CellArray> mine = messages::cell_arrays(g);
    for (std::size_t k = 0; k < arrays.size(); ++k) {
      const auto got = static_cast<std::uint64_t>(mine[k].values->size());
      if (got != width[k] * count) {
        throw RunFailure{rank_name(r), step,
                         "gas_fields." + arrays[k].name + ": " + std::to_string(got) +
                             " values, where rank 0's array has " + std::to_string(width[k]) +
                             " per cell: " + std::to_string(width[k] * count) + " for its " +
                             std::to_string(count) + " cells",
                         kFailure};
      }
      std::copy_n(mine[k].values->data(), got, arrays[k].values->mutable_data() + width[k] * first);
    }
    received_bytes_[r] += sizeof(double) * values_of(mine);
    // Ready only: its solid cells and wall faces (whole-grid indices, above rank r - 1's).
    base.mutable_solid_cell()->Add(g.solid_cell().begin(), g.solid_cell().end());
    base.mutable_wall_face()->Add(g.wall_face().begin(), g.wall_face().end());
  }
  base.clear_planes();
}

v1::Envelope CfdLink::merge(std::vector<v1::Envelope> replies) {
  if (replies.size() == 1) {
    return std::move(replies[0]);
  }
  const std::uint64_t step = replies[0].step();
  v1::Envelope out = slowest_rank_header(replies, v1::ROLE_CFD);
  std::vector<v1::GasFields*> pieces;
  pieces.reserve(replies.size());
  for (auto& e : replies) {
    pieces.push_back(e.mutable_gas_fields());
  }
  if (!pieces[0]->has_planes() || pieces[0]->planes().count() != planes_[0].count()) {
    throw RunFailure{rank_name(0), step, "gas_fields.planes: not the planes of its ready",
                     kFailure};
  }
  join(pieces, step);
  out.mutable_gas_fields()->Swap(pieces[0]);
  ++steps_received_;
  return out;
}

std::string CfdLink::summary() const {
  if (planes_.size() < 2) return "";
  std::ostringstream os;
  for (std::size_t r = 0; r < planes_.size(); ++r) {
    const double per_sent =
        steps_sent_ > 0 ? static_cast<double>(sent_bytes_[r]) / static_cast<double>(steps_sent_)
                        : 0.0;
    const double per_received = steps_received_ > 0 ? static_cast<double>(received_bytes_[r]) /
                                                          static_cast<double>(steps_received_)
                                                    : 0.0;
    os << "[coupler] " << rank_name(r) << ": z-planes " << planes_[r].first() << " to "
       << planes_[r].first() + planes_[r].count() - 1 << " ("
       << cells_per_plane_ * planes_[r].count() << " cells); per coupling step "
       << per_sent / 1024.0 << " KiB of cell arrays sent to it, " << per_received / 1024.0
       << " KiB received (" << steps_sent_ << " steps)\n";
  }
  return os.str();
}

}  // namespace wurster::coupler
