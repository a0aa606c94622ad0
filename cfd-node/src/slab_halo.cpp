// CommunicatorSlabs (slab_halo.hpp): the halo exchange of plane arrays as one all-to-all
// of byte buffers (Communicator::exchange_known: every rank knows what it gets), so a ghost
// plane whose owner is not the next rank (ranks of one plane) comes from its owner as well.
#include "wurster/cfd/slab_halo.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace wurster::cfd {

CommunicatorSlabs::CommunicatorSlabs(parallel::Communicator& comm, int n_z, int ghosts)
    : comm_(comm) {
  if (ghosts < 0) throw std::invalid_argument("slab halo: ghosts < 0");
  for (int r = 0; r < comm.size(); ++r)
    windows_.push_back(slab_window(n_z, comm.size(), r, ghosts));
}

namespace {

// The planes of `from`'s own that `to` holds as ghosts, in order: [a, b) (empty: a >= b).
std::array<int, 2> shared_planes(const SlabWindow& from, const SlabWindow& to) {
  const int a = std::max(from.own.z0, to.lo);
  const int b = std::min(from.own.z1, to.hi);
  return {a, b};
}

}  // namespace

void CommunicatorSlabs::exchange(std::span<const PlaneField> fields) {
  const auto p = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  const SlabWindow& mine = windows_[me];
  std::size_t per_plane = 0;  // all fields' values of one plane
  for (const PlaneField& f : fields) per_plane += f.per_plane;
  std::vector<parallel::Bytes> send(p);
  std::vector<std::size_t> recv_bytes(p, 0);
  for (std::size_t r = 0; r < p; ++r) {
    if (r == me) continue;
    const auto out = shared_planes(mine, windows_[r]);
    for (int z = out[0]; z < out[1]; ++z) {
      for (const PlaneField& f : fields) {
        const auto* b = reinterpret_cast<const std::byte*>(
            f.data + static_cast<std::size_t>(z - mine.lo) * f.per_plane);
        send[r].insert(send[r].end(), b, b + f.per_plane * sizeof(double));
      }
    }
    const auto in = shared_planes(windows_[r], mine);
    if (in[1] > in[0]) {
      recv_bytes[r] = static_cast<std::size_t>(in[1] - in[0]) * per_plane * sizeof(double);
    }
  }
  const auto got = comm_.exchange_known(send, recv_bytes);
  for (std::size_t r = 0; r < p; ++r) {
    if (r == me) continue;
    const auto in = shared_planes(windows_[r], mine);
    std::size_t at = 0;
    for (int z = in[0]; z < in[1]; ++z) {
      for (const PlaneField& f : fields) {
        std::memcpy(f.data + static_cast<std::size_t>(z - mine.lo) * f.per_plane,
                    got[r].data() + at, f.per_plane * sizeof(double));
        at += f.per_plane * sizeof(double);
      }
    }
  }
}

std::vector<double> CommunicatorSlabs::gather(const double* data, std::size_t per_plane) {
  const SlabWindow& mine = window();
  const auto* b = reinterpret_cast<const std::byte*>(
      data + static_cast<std::size_t>(mine.own.z0 - mine.lo) * per_plane);
  const auto all = comm_.gather(parallel::Bytes(
      b, b + static_cast<std::size_t>(mine.own.planes()) * per_plane * sizeof(double)));
  std::vector<double> whole;
  if (comm_.rank() != 0) return whole;
  whole.resize(static_cast<std::size_t>(mine.n_z) * per_plane);
  for (std::size_t r = 0; r < all.size(); ++r) {
    const SlabWindow& w = windows_[r];
    const std::size_t want = static_cast<std::size_t>(w.own.planes()) * per_plane * sizeof(double);
    if (all[r].size() != want) {
      throw std::runtime_error("slab halo: gather got " + std::to_string(all[r].size()) +
                               " bytes from rank " + std::to_string(r) + ", expected " +
                               std::to_string(want));
    }
    std::memcpy(whole.data() + static_cast<std::size_t>(w.own.z0) * per_plane, all[r].data(), want);
  }
  return whole;
}

}  // namespace wurster::cfd
