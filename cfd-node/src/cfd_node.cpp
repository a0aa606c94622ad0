#include "wurster/cfd/cfd_node.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "wurster/cfd/fv_backend.hpp"
#include "wurster/cfd/slab_decomposition.hpp"
#include "wurster/messages/protocol.hpp"

namespace wurster::cfd {

std::unique_ptr<Backend> make_backend(const config::Config& cfg) {
  BackendRegistry registry;
  register_builtin_backends(registry);
  try {
    return registry.create(cfg.get_string("cfd.backend"));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(std::string("cfd.backend: ") + e.what());
  }
}

CfdNode::CfdNode(std::ostream& log, CellRanks* ranks) : ranks_(ranks), log_(log) {}

CfdNode::CfdNode(std::ostream& log, SlabRanks slabs) : slab_ranks_(std::move(slabs)), log_(log) {}

void CfdNode::cut(v1::GasFields& gas) const {
  if (!ranked()) return;
  const std::uint64_t plane = std::uint64_t{grid_.cells(0)} * grid_.cells(1);
  // The planes held: the slab's window, or the whole grid (stage 1).
  const std::uint64_t lo = slabs_ ? static_cast<std::uint64_t>(slabs_->window().lo) : 0;
  const std::uint64_t cells =
      plane * (slabs_ ? static_cast<std::uint64_t>(slabs_->window().planes()) : grid_.cells(2));
  const std::uint64_t first = plane * (planes_.first() - lo);
  const std::uint64_t count = plane * planes_.count();
  for (const auto& a : messages::cell_arrays(gas)) {
    const auto width = static_cast<std::uint64_t>(a.values->size()) / cells;
    double* v = a.values->mutable_data();
    std::copy(v + width * first, v + width * (first + count), v);  // to the front
    a.values->Truncate(static_cast<int>(width * count));
  }
  // The Ready's solid cells and wall faces of this rank's cells (a z-face goes with the rank
  // of its lower cell), in whole-grid indices.
  auto keep = [&](auto* list, std::uint64_t per_cell) {
    int n = 0;
    for (const auto x : *list) {
      const std::uint64_t c = x / per_cell;
      if (c >= first && c < first + count) {
        list->Set(n++, static_cast<std::uint32_t>(x + per_cell * plane * lo));
      }
    }
    list->Truncate(n);
  };
  keep(gas.mutable_solid_cell(), 1);
  keep(gas.mutable_wall_face(), 3);
  *gas.mutable_planes() = planes_;
  if (rank_index() != 0) gas.clear_balance();  // rank 0's is the whole gas's
}

v1::CfdAdvance CfdNode::window_request(const v1::CfdAdvance& mine) const {
  v1::CfdAdvance held = mine;
  held.clear_planes();
  const SlabWindow& w = slabs_->window();
  const std::uint64_t plane = std::uint64_t{grid_.cells(0)} * grid_.cells(1);
  const std::uint64_t own = plane * planes_.count();
  const std::uint64_t at = plane * static_cast<std::uint64_t>(w.own.z0 - w.lo);
  const std::vector<messages::CellArray> arrays = messages::cell_arrays(held);
  // Every rank must exchange the same arrays: a mask of those it got, the same on all ranks.
  double mask = 0.0;
  for (std::size_t k = 0; k < arrays.size(); ++k) {
    if (!arrays[k].values->empty()) mask += std::ldexp(1.0, static_cast<int>(k));
  }
  double range[2] = {mask, -mask};
  slabs_->max(range);
  if (range[0] != mask || -range[1] != mask) {
    throw node::NodeError("cfd_advance", "rank " + std::to_string(rank_index()) +
                                             " got other per-cell arrays than another rank "
                                             "(every rank needs the same)");
  }
  std::vector<PlaneField> fields;
  for (const auto& a : arrays) {
    if (a.values->empty()) continue;
    const auto width = static_cast<std::uint64_t>(a.values->size()) / own;
    std::vector<double> v(width * plane * static_cast<std::uint64_t>(w.planes()), 0.0);
    std::copy(a.values->begin(), a.values->end(),
              v.begin() + static_cast<std::ptrdiff_t>(width * at));
    a.values->Assign(v.begin(), v.end());
    fields.push_back({a.values->mutable_data(), width * plane});
  }
  slabs_->exchange(fields);  // the ghost planes' fields from their owners
  return held;
}

v1::CfdAdvance CfdNode::whole_request(const v1::CfdAdvance& mine) const {
  // Stage 1 (docs/parallel-cfd.md): the whole grid on every rank. Stage 2 advances each
  // rank's own planes (and ghost planes) instead, and this allgather goes.
  v1::CfdAdvance whole = mine;
  whole.clear_planes();
  const std::uint64_t plane = std::uint64_t{grid_.cells(0)} * grid_.cells(1);
  const std::uint64_t own = plane * planes_.count();
  const std::vector<messages::CellArray> arrays = messages::cell_arrays(whole);
  // One block per rank: a mask of the arrays it got, then its values of each of them.
  double mask = 0.0;
  std::uint64_t width = 0;
  for (std::size_t k = 0; k < arrays.size(); ++k) {
    if (arrays[k].values->empty()) continue;
    mask += std::ldexp(1.0, static_cast<int>(k));
    width += static_cast<std::uint64_t>(arrays[k].values->size()) / own;
  }
  const int n = ranks_->size();
  std::vector<int> counts(static_cast<std::size_t>(n));
  std::vector<std::uint64_t> start(counts.size() + 1, 0);
  for (int r = 0; r < n; ++r) {
    const SlabPlanes p = slab_planes(static_cast<int>(grid_.cells(2)), n, r);
    counts[static_cast<std::size_t>(r)] =
        static_cast<int>(1 + width * plane * static_cast<std::uint64_t>(p.planes()));
    start[static_cast<std::size_t>(r) + 1] =
        start[static_cast<std::size_t>(r)] + static_cast<std::uint64_t>(counts[r]);
  }
  std::vector<double> values(start.back());
  const auto me = static_cast<std::size_t>(ranks_->rank());
  double* at = values.data() + start[me];
  *at++ = mask;
  for (const auto& a : arrays) at = std::copy(a.values->begin(), a.values->end(), at);
  ranks_->allgather(values, counts);
  for (int r = 0; r < n; ++r) {
    if (values[start[static_cast<std::size_t>(r)]] != mask) {
      throw node::NodeError("cfd_advance", "rank " + std::to_string(r) +
                                               " got other per-cell arrays than rank " +
                                               std::to_string(me) + " (every rank needs the same)");
    }
  }
  std::uint64_t before = 0;  // values per cell of the arrays before this one in a block
  for (const auto& a : arrays) {
    if (a.values->empty()) continue;
    const auto w = static_cast<std::uint64_t>(a.values->size()) / own;
    a.values->Resize(static_cast<int>(w * plane * grid_.cells(2)), 0.0);
    for (int r = 0; r < n; ++r) {
      const SlabPlanes p = slab_planes(static_cast<int>(grid_.cells(2)), n, r);
      const std::uint64_t cells = plane * static_cast<std::uint64_t>(p.planes());
      const double* from = values.data() + start[static_cast<std::size_t>(r)] + 1 + before * cells;
      std::copy_n(from, w * cells,
                  a.values->mutable_data() + w * plane * static_cast<std::uint64_t>(p.z0));
    }
    before += w;
  }
  return whole;
}

std::vector<std::string> CfdNode::capabilities() const {
  std::vector<std::string> out;
  for (const auto& info : backend_infos()) {
    out.push_back("backend:" + info.name);
  }
  out.push_back("grid:uniform-cartesian");
  return out;
}

v1::Ready CfdNode::init(const config::Config& cfg) {
  if (ranked() && cfg.get_string("cfd.backend") != "fv") {
    throw config::ConfigError("cfd.backend: '" + cfg.get_string("cfd.backend") +
                              "' under mpirun: only the fv gas solver runs over ranks "
                              "(cfd.ranks, docs/parallel-cfd.md)");
  }
  backend_ = make_backend(cfg);
  if (on_slabs()) {
    // Each rank holds its slab (docs/parallel-cfd.md, stage 2); the parts not divided into
    // slabs are refused by FvBackend::init with their keys.
    const auto n_z = static_cast<int>(cfg.get_int3("grid.cells")[2]);
    try {
      slabs_ = slab_ranks_.make(n_z);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(std::string("cfd.ranks: ") + e.what() +
                                " (grid.cells z = " + std::to_string(n_z) + ")");
    }
    dynamic_cast<FvBackend&>(*backend_).divide_into_slabs(slabs_);
  }
  report_interval_ = cfg.get_double("run.output_interval");
  v1::Ready ready;
  *ready.mutable_gas() = backend_->init(cfg);
  grid_ = ready.gas().grid();
  if (ranked()) {
    SlabPlanes own;
    try {
      own = slab_planes(static_cast<int>(grid_.cells(2)), rank_total(), rank_index());
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(std::string("cfd.ranks: ") + e.what() +
                                " (grid.cells z = " + std::to_string(grid_.cells(2)) + ")");
    }
    planes_.set_first(static_cast<std::uint32_t>(own.z0));
    planes_.set_count(static_cast<std::uint32_t>(own.planes()));
    cut(*ready.mutable_gas());
  }
  return ready;
}

v1::Envelope CfdNode::handle(const v1::Envelope& request) {
  if (!request.has_cfd_advance()) {
    throw node::NodeError("envelope.payload", "cfd-node serves cfd_advance only, got " +
                                                  messages::payload_name(request));
  }
  const v1::CfdAdvance& got = request.cfd_advance();
  const auto& g = got.grid();
  for (int d = 0; d < 3; ++d) {
    if (g.cells(d) != grid_.cells(d) || g.lower(d) != grid_.lower(d) ||
        g.upper(d) != grid_.upper(d)) {
      throw node::NodeError("cfd_advance.grid", "grid differs from the one cfd-node reported");
    }
  }
  if (got.has_planes() != ranked() || (ranked() && (got.planes().first() != planes_.first() ||
                                                    got.planes().count() != planes_.count()))) {
    throw node::NodeError("cfd_advance.planes",
                          ranked() ? "not the planes this rank owns (its ready's)"
                                   : "set, but this cfd-node holds the whole grid");
  }
  v1::Envelope reply;
  const auto phases_before = backend_->phase_seconds();
  try {
    *reply.mutable_gas_fields() = backend_->advance(slabs_     ? window_request(got)
                                                    : ranked() ? whole_request(got)
                                                               : got);
  } catch (const std::invalid_argument& e) {
    throw node::NodeError("cfd_advance", e.what());
  }
  cut(*reply.mutable_gas_fields());
  node::add_phase_seconds(reply, phases_before, backend_->phase_seconds());
  ++advances_;
  // A computed distributor split is logged every output interval, with the tube flow; by
  // rank 0 alone (on slabs every rank takes part in the summaries: sums over the ranks).
  since_report_ += got.dt();
  if (since_report_ >= report_interval_ - 1e-9 * got.dt()) {
    since_report_ = 0.0;
    if (rank() != 0 && !slabs_) return reply;
    const std::string split = backend_->summary({Diagnostic::Topic::kDistributorSplit});
    const std::string flows =
        backend_->summary({Diagnostic::Topic::kDistributorSplit, Diagnostic::Topic::kTubeFlow});
    // The pressure drop with the time it holds at, "cfd-node: t = T s: fv: pressure drop
    // ... P Pa" (bench/run-schemes.sh averages it over its window).
    const std::string dp = backend_->summary({Diagnostic::Topic::kPressureDrop});
    if (rank() != 0) return reply;
    if (!split.empty()) log_ << flows;
    if (!dp.empty()) {
      log_ << "cfd-node: t = " << request.time() + got.dt() << " s: " << dp;
    }
  }
  return reply;
}

std::vector<std::string> CfdNode::checkpoint(const std::string& dir) {
  // Several ranks: rank 0 writes the whole grid's cfd.state for all (on slabs gathered from
  // the ranks, collective; in stage 1 every rank holds it), so the checkpoint is the one of a
  // single process and restarts on any rank count.
  if (rank() != 0 && !slabs_) return {};
  backend_->save_state((std::filesystem::path(dir) / "cfd.state").string());
  if (rank() != 0) return {};
  return {"cfd.state"};
}

v1::Ready CfdNode::restore(const std::string& dir) {
  v1::Ready ready;
  try {
    *ready.mutable_gas() =
        backend_->load_state((std::filesystem::path(dir) / "cfd.state").string());
  } catch (const std::logic_error& e) {
    throw node::NodeError("welcome.restart_directory", e.what());
  }
  cut(*ready.mutable_gas());
  return ready;
}

std::string CfdNode::summary() const {
  if (!ranked()) return "";
  std::ostringstream os;
  os << "z-planes " << planes_.first() << " to " << planes_.first() + planes_.count() - 1;
  const double steps = static_cast<double>(std::max<std::uint64_t>(advances_, 1));
  if (slabs_) {
    const SlabWindow& w = slabs_->window();
    os << ", held " << w.lo << " to " << w.hi - 1;
    if (slab_ranks_.peak_memory_mib) {
      os << ", peak resident memory " << slab_ranks_.peak_memory_mib() << " MiB";
    }
    if (slab_ranks_.bytes_sent) {
      os << "; the slab halo and reductions sent the other ranks "
         << static_cast<double>(slab_ranks_.bytes_sent()) / steps / 1024.0
         << " KiB per coupling step (" << advances_ << " steps)";
    }
    return os.str();
  }
  os << "; the allgather of the coupling fields (stage 1) sent the other ranks "
     << static_cast<double>(ranks_->bytes_sent()) / steps / 1024.0 << " KiB per coupling step ("
     << advances_ << " steps)";
  return os.str();
}

}  // namespace wurster::cfd
