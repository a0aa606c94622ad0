#include "wurster/dem/parallel/slab_halo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace wurster::dem::parallel {

namespace {

// What travels between ranks, as plain records (copied byte by byte).
struct ParticleRecord {
  std::uint64_t id;
  double x[3], v[3], w[3], f[3], t[3], fw[3];
  double d, rho;
  // The external force (a coupler's, DemSolver::set_external_forces) and its value at the
  // end of the interval: a particle that migrates within a coupling step keeps its force.
  double fe[3], fe_end[3];
};
struct PairRecord {
  std::uint64_t a, b;  // a < b: the spring is seen from a (dem_state.hpp)
  double shear[3], rolling[3];
};
struct WallRecord {
  std::uint64_t id;
  std::int32_t wall, part;
  double shear[3], rolling[3];
};

/// Particles with the springs that go with them.
struct Parcel {
  std::vector<ParticleRecord> particles;
  std::vector<PairRecord> pairs;
  std::vector<WallRecord> walls;
};

template <class T>
void put(Bytes& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::uint64_t n = v.size();
  const auto* np = reinterpret_cast<const std::byte*>(&n);
  out.insert(out.end(), np, np + sizeof n);
  const auto* p = reinterpret_cast<const std::byte*>(v.data());
  out.insert(out.end(), p, p + n * sizeof(T));
}

template <class T>
void take(const Bytes& in, std::size_t& at, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (at + sizeof n > in.size()) {
    throw std::runtime_error("DEM halo: a truncated message");
  }
  std::memcpy(&n, in.data() + at, sizeof n);
  at += sizeof n;
  if (n > (in.size() - at) / sizeof(T)) {
    throw std::runtime_error("DEM halo: a truncated message");
  }
  const std::size_t old = v.size();
  v.resize(old + n);
  std::memcpy(static_cast<void*>(v.data() + old), in.data() + at, n * sizeof(T));
  at += n * sizeof(T);
}

Bytes pack(const Parcel& p) {
  Bytes out;
  put(out, p.particles);
  put(out, p.pairs);
  put(out, p.walls);
  return out;
}

/// Appends the parcel that starts at `at` in `in` to `p`; `at` then points past it.
void unpack_into(const Bytes& in, std::size_t& at, Parcel& p) {
  take(in, at, p.particles);
  take(in, at, p.pairs);
  take(in, at, p.walls);
}

void unpack_into(const Bytes& in, Parcel& p) {
  std::size_t at = 0;
  unpack_into(in, at, p);
}

void copy3(const Eigen::Vector3d& a, double* out) {
  out[0] = a.x();
  out[1] = a.y();
  out[2] = a.z();
}
Eigen::Vector3d vec(const double* a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

ParticleRecord record(const DemState& st, std::size_t i) {
  ParticleRecord r{};
  r.id = st.id[i];
  copy3(st.position[i], r.x);
  copy3(st.velocity[i], r.v);
  copy3(st.angular_velocity[i], r.w);
  if (!st.force.empty()) {
    copy3(st.force[i], r.f);
    copy3(st.torque[i], r.t);
    copy3(st.wall_force[i], r.fw);
  }
  r.d = st.diameter[i];
  r.rho = st.density[i];
  return r;
}

std::vector<PairRecord> pair_records(const std::vector<PairSpring>& springs) {
  std::vector<PairRecord> out;
  for (const PairSpring& s : springs) {
    PairRecord r{};
    r.a = s.id_a;
    r.b = s.id_b;
    copy3(s.shear, r.shear);
    copy3(s.rolling, r.rolling);
    out.push_back(r);
  }
  return out;
}

WallRecord wall_record(const WallSpring& s) {
  WallRecord r{};
  r.id = s.id;
  r.wall = s.wall;
  r.part = s.part;
  copy3(s.shear, r.shear);
  copy3(s.rolling, r.rolling);
  return r;
}

/// One buffer per rank (none to itself): the particles it will own, then its new ghosts.
std::vector<Bytes> pack_all(const std::vector<Parcel>& owned, const std::vector<Parcel>& ghosts,
                            std::size_t me) {
  std::vector<Bytes> send(owned.size());
  for (std::size_t r = 0; r < owned.size(); ++r) {
    if (r != me) {
      send[r] = pack(owned[r]);
      const Bytes g = pack(ghosts[r]);
      send[r].insert(send[r].end(), g.begin(), g.end());
    }
  }
  return send;
}

/// The springs of a pool by particle id: (id, index in the pool), sorted.
std::vector<std::pair<std::uint64_t, std::uint32_t>> index_by_id(
    const std::vector<PairRecord>& pool) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> by_id;
  by_id.reserve(2 * pool.size());
  for (std::size_t k = 0; k < pool.size(); ++k) {
    by_id.emplace_back(pool[k].a, static_cast<std::uint32_t>(k));
    by_id.emplace_back(pool[k].b, static_cast<std::uint32_t>(k));
  }
  std::sort(by_id.begin(), by_id.end());
  return by_id;
}

/// Appends to `out` the springs of particle `id` in the pool.
void springs_of(std::uint64_t id, const std::vector<PairRecord>& pool,
                const std::vector<std::pair<std::uint64_t, std::uint32_t>>& by_id,
                std::vector<PairRecord>& out) {
  auto it = std::lower_bound(by_id.begin(), by_id.end(), std::make_pair(id, std::uint32_t{0}));
  for (; it != by_id.end() && it->first == id; ++it) {
    out.push_back(pool[it->second]);
  }
}

/// The local state of the adopting solver: particles sorted by id, ghost flags, the springs
/// whose two particles are both here (one copy each).
DemState local_state(const DemState& old, std::vector<std::pair<ParticleRecord, char>>& all,
                     std::vector<PairRecord>& pairs, const std::vector<WallRecord>& walls,
                     std::vector<char>& ghost) {
  std::sort(all.begin(), all.end(),
            [](const auto& x, const auto& y) { return x.first.id < y.first.id; });
  DemState st;
  st.time = old.time;
  st.wall_names = old.wall_names;
  const std::size_t n = all.size();
  ghost.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleRecord& r = all[i].first;
    if (i > 0 && all[i - 1].first.id == r.id) {
      throw std::logic_error("DEM halo: particle id " + std::to_string(r.id) +
                             " arrived twice (owned and ghost)");
    }
    ghost[i] = all[i].second;
    st.id.push_back(r.id);
    st.position.push_back(vec(r.x));
    st.velocity.push_back(vec(r.v));
    st.angular_velocity.push_back(vec(r.w));
    st.force.push_back(vec(r.f));
    st.torque.push_back(vec(r.t));
    st.wall_force.push_back(vec(r.fw));
    st.diameter.push_back(r.d);
    st.density.push_back(r.rho);
  }
  std::sort(pairs.begin(), pairs.end(), [](const PairRecord& x, const PairRecord& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  auto here = [&](std::uint64_t id) { return std::binary_search(st.id.begin(), st.id.end(), id); };
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const PairRecord& p = pairs[k];
    // Every copy of a spring is the same (both ranks computed the pair alike): keep one.
    if (k > 0 && pairs[k - 1].a == p.a && pairs[k - 1].b == p.b) {
      continue;
    }
    if (here(p.a) && here(p.b)) {
      st.pairs.push_back(PairSpring{p.a, p.b, vec(p.shear), vec(p.rolling)});
    }
  }
  for (const WallRecord& w : walls) {
    st.walls.push_back(WallSpring{w.id, w.wall, w.part, vec(w.shear), vec(w.rolling)});
  }
  return st;
}

/// The external force of particle i (and its end value) into its record.
void carry_external(const DemSolver& solver, std::size_t i, ParticleRecord& r) {
  copy3(solver.external_forces()[i], r.fe);
  if (!solver.external_forces_end().empty()) {
    copy3(solver.external_forces_end()[i], r.fe_end);
  }
}

/// After adopt (which clears them): each particle's external force again, from its record
/// (`all` in local order, `ids` its ids).
void restore_external(DemSolver& solver, const std::vector<std::uint64_t>& ids,
                      const std::vector<std::pair<ParticleRecord, char>>& all, bool with_end) {
  std::vector<double> fe(3 * all.size()), fe_end(with_end ? 3 * all.size() : 0);
  for (std::size_t i = 0; i < all.size(); ++i) {
    std::copy_n(all[i].first.fe, 3, fe.data() + 3 * i);
    if (with_end) {
      std::copy_n(all[i].first.fe_end, 3, fe_end.data() + 3 * i);
    }
  }
  solver.set_external_forces(ids, fe, fe_end);
}

/// CPU seconds of the calling thread (the one that advances; the halo runs on it).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Adds to `into` what the communicator sent, and the wall and CPU time that passed, since
/// it was made.
class Metered {
 public:
  Metered(const Communicator& comm, Traffic& into, double& seconds, double& cpu)
      : comm_(comm), before_(comm.traffic()), into_(into), seconds_(seconds), cpu_(cpu) {}
  Metered(const Metered&) = delete;
  Metered& operator=(const Metered&) = delete;
  ~Metered() {
    const Traffic& now = comm_.traffic();
    into_.bytes += now.bytes - before_.bytes;
    into_.messages += now.messages - before_.messages;
    into_.collectives += now.collectives - before_.collectives;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    cpu_ += thread_cpu_seconds() - cpu0_;
  }

 private:
  const Communicator& comm_;
  Traffic before_;
  Traffic& into_;
  double& seconds_;
  double& cpu_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double cpu0_ = thread_cpu_seconds();
};

}  // namespace

SlabHalo::SlabHalo(Communicator& comm, double cutoff) : comm_(comm), cutoff_(cutoff) {
  if (!(cutoff > 0.0) || !std::isfinite(cutoff)) {
    throw std::invalid_argument("DEM halo: the ghost cutoff must be finite and > 0, got " +
                                std::to_string(cutoff) + " m");
  }
  const auto p = static_cast<std::size_t>(comm_.size());
  cuts_.assign(p + 1, 0.0);
  cuts_.front() = -std::numeric_limits<double>::infinity();
  cuts_.back() = std::numeric_limits<double>::infinity();
  send_idx_.resize(p);
  recv_idx_.resize(p);
}

int SlabHalo::owner(double c) const {
  // Rank r holds [cuts_[r], cuts_[r + 1]): the number of inner cuts at or below c.
  const auto first = cuts_.begin() + 1, last = cuts_.end() - 1;
  return static_cast<int>(std::upper_bound(first, last, c) - first);
}

void SlabHalo::balance(const DemState& st, const std::vector<char>& ghost, bool (&external)[2]) {
  // The bounding box of all particles, its longest axis, and a histogram of the particles
  // along it (all ranks reduce the same numbers, so all get the same cuts).
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < st.id.size(); ++i) {
    if (ghost.empty() || ghost[i] == 0) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], st.position[i][a]);
        hi[a] = std::max(hi[a], st.position[i][a]);
      }
    }
  }
  // One reduction for both ends of the box: the maximum of -lo is -(the minimum of lo).
  // With them, whether any rank holds external forces (and end values): a rank that owns
  // nothing has none, but must keep those of the migrants it gets.
  double box[8] = {-lo[0],
                   -lo[1],
                   -lo[2],
                   hi[0],
                   hi[1],
                   hi[2],
                   external[0] ? 1.0 : 0.0,
                   external[1] ? 1.0 : 0.0};
  comm_.max(box);
  external[0] = box[6] > 0.0;
  external[1] = box[7] > 0.0;
  for (int a = 0; a < 3; ++a) {
    lo[a] = -box[a];
    hi[a] = box[3 + a];
  }
  axis_ = 0;
  for (int a = 1; a < 3; ++a) {
    if (hi[a] - lo[a] > hi[axis_] - lo[axis_]) {
      axis_ = a;
    }
  }
  const auto p = static_cast<std::size_t>(comm_.size());
  if (!(hi[axis_] > lo[axis_])) {
    // All particles at one point (one particle, or none): nothing to divide. Rank 0 keeps
    // them and no rank is within reach of another's slab (no ghosts, nothing to refresh);
    // every rank knows it from the reduced box, so none reduces a histogram, and from now
    // on the ranks go solo: they exchange nothing at the steps or at the builds.
    std::fill(cuts_.begin() + 1, cuts_.end(), std::numeric_limits<double>::infinity());
    solo_ = true;
    return;
  }
  constexpr std::size_t kBins = 4096;
  const double l = lo[axis_], width = (hi[axis_] - l) / static_cast<double>(kBins);
  // The bins and, last, the particle count: one reduction (counts, exact in any order).
  std::vector<double> hist(kBins + 1, 0.0);
  for (std::size_t i = 0; i < st.id.size(); ++i) {
    if ((ghost.empty() || ghost[i] == 0) && width > 0.0) {
      const double b = std::floor((st.position[i][axis_] - l) / width);
      hist[static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(kBins - 1)))] += 1.0;
      hist[kBins] += 1.0;
    }
  }
  comm_.sum(hist);
  const double total = hist[kBins];
  // Cut r at the first bin edge with at least r/P of the particles below it.
  double below = 0.0;
  std::size_t edge = 0;
  for (std::size_t r = 1; r < p; ++r) {
    const double target = total * static_cast<double>(r) / static_cast<double>(p);
    while (edge < kBins && below < target) {
      below += hist[edge++];
    }
    cuts_[r] = l + width * static_cast<double>(edge);
  }
}

double SlabHalo::gap(double c, std::size_t s) const {
  return c < cuts_[s] ? cuts_[s] - c : c >= cuts_[s + 1] ? c - cuts_[s + 1] : 0.0;
}

struct SlabHalo::Deal {
  std::vector<Parcel> owned, ghosts;  // by destination rank (this rank's own included)
};

void SlabHalo::deal(const DemSolver& solver, const DemState& st, const std::vector<char>& old_ghost,
                    Deal& out) {
  // Every spring this rank holds (the pairs with a particle it owns): all springs of each
  // particle it owns, for the one pair pass that computed them here.
  const std::vector<PairRecord> pool = pair_records(st.pairs);
  const auto by_id = index_by_id(pool);
  const bool external = !solver.external_forces().empty();
  const auto p = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  std::size_t w = 0;  // st.walls is in storage (id) order
  for (std::size_t i = 0; i < st.id.size(); ++i) {
    if (!old_ghost.empty() && old_ghost[i] != 0) {
      continue;
    }
    const double c = st.position[i][axis_];
    const auto dest = static_cast<std::size_t>(owner(c));
    Parcel& to = out.owned[dest];
    to.particles.push_back(record(st, i));
    if (external) {
      carry_external(solver, i, to.particles.back());
    }
    if (dest != me) {
      const std::size_t before = to.pairs.size();
      springs_of(st.id[i], pool, by_id, to.pairs);
      stats_.springs_carried += to.pairs.size() - before;
      ++stats_.migrated;
      if (stats_.redistributions > 0) {
        ++stats_.crossed;  // it crossed a slab boundary (or the boundary moved past it)
        stats_.springs_crossed += to.pairs.size() - before;
      }
    }
    while (w < st.walls.size() && st.walls[w].id < st.id[i]) {
      ++w;
    }
    for (; w < st.walls.size() && st.walls[w].id == st.id[i]; ++w) {
      to.walls.push_back(wall_record(st.walls[w]));
    }
    // A ghost on every other rank whose slab is within the cutoff, sent by this rank (the
    // particle's owner until now) with its springs; one this rank keeps as a ghost has
    // them here already.
    for (std::size_t s = 0; s < p; ++s) {
      if (s == dest || gap(c, s) > cutoff_) {
        continue;
      }
      Parcel& g = out.ghosts[s];
      g.particles.push_back(to.particles.back());
      if (s != me) {
        const std::size_t before = g.pairs.size();
        springs_of(st.id[i], pool, by_id, g.pairs);
        stats_.springs_carried += g.pairs.size() - before;
        ++stats_.ghosts_sent;
      }
    }
  }
}

void SlabHalo::redistribute(DemSolver& solver) {
  // One exchange: each particle goes from its owner until now to its new owner (migration,
  // with its springs) and as a ghost to every other rank whose slab is within the cutoff.
  const Metered meter(comm_, stats_.build_traffic, stats_.build_seconds, stats_.build_cpu);
  if (solo_) {
    // Rank 0 holds the one point alone (balance): its builds are its own (no insertion
    // adds a particle during a run, so the point stays one point).
    for (std::size_t i = 1; i < solver.size(); ++i) {
      if (solver.positions()[i] != solver.positions()[0]) {
        throw std::logic_error("DEM halo: particles held alone at one point moved apart");
      }
    }
    ++stats_.redistributions;
    return;
  }
  const DemState st = solver.state();
  const std::vector<char> old_ghost = solver.ghosts();
  // External forces (and end values) to carry: a coupled run's (carry_external); adopt
  // clears them, and they are restored on every rank if any rank has them.
  bool external[2] = {!solver.external_forces().empty(), !solver.external_forces_end().empty()};
  balance(st, old_ghost, external);
  const auto p = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  Deal d{std::vector<Parcel>(p), std::vector<Parcel>(p)};
  deal(solver, st, old_ghost, d);
  Parcel& kept = d.owned[me];
  std::vector<PairRecord> pool = pair_records(st.pairs);
  std::vector<std::pair<ParticleRecord, char>> all;
  {
    const std::vector<Bytes> got = comm_.exchange(pack_all(d.owned, d.ghosts, me));
    Parcel in, in_ghosts;
    for (std::size_t r = 0; r < p; ++r) {
      if (r != me) {
        std::size_t at = 0;
        unpack_into(got[r], at, in);
        unpack_into(got[r], at, in_ghosts);
      }
    }
    // Walls: this rank's kept particles' (id order), then the migrants' by source rank.
    kept.particles.insert(kept.particles.end(), in.particles.begin(), in.particles.end());
    kept.walls.insert(kept.walls.end(), in.walls.begin(), in.walls.end());
    pool.insert(pool.end(), in.pairs.begin(), in.pairs.end());
    pool.insert(pool.end(), in_ghosts.pairs.begin(), in_ghosts.pairs.end());
    for (const ParticleRecord& r : kept.particles) {
      all.emplace_back(r, 0);
    }
    for (const auto* g : {&d.ghosts[me].particles, &in_ghosts.particles}) {
      for (const ParticleRecord& r : *g) {
        all.emplace_back(r, 1);
      }
    }
  }
  std::vector<char> ghost;
  const DemState local = local_state(st, all, pool, kept.walls, ghost);
  index_ghosts(local, ghost);
  solver.adopt(local, std::move(ghost));
  if (external[0]) {
    restore_external(solver, local.id, all, external[1]);
  }
  ++stats_.redistributions;
  stats_.owned = kept.particles.size();
  stats_.ghosts = local.id.size() - kept.particles.size();
}

void SlabHalo::index_ghosts(const DemState& local, const std::vector<char>& ghost) {
  // Who sends whom which ghost's motion at each refresh, in increasing id on both sides: the
  // owner every ghost of another rank's slab, the receiver its ghosts by their owner.
  const auto p = static_cast<std::size_t>(comm_.size());
  const auto me = static_cast<std::size_t>(comm_.rank());
  for (std::size_t r = 0; r < p; ++r) {
    send_idx_[r].clear();
    recv_idx_[r].clear();
  }
  for (std::size_t i = 0; i < local.id.size(); ++i) {
    const double c = local.position[i][axis_];
    if (ghost[i] != 0) {
      recv_idx_[static_cast<std::size_t>(owner(c))].push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    for (std::size_t s = 0; s < p; ++s) {
      if (s != me && gap(c, s) <= cutoff_) {
        send_idx_[s].push_back(static_cast<std::uint32_t>(i));
      }
    }
  }
}

bool SlabHalo::refresh(DemSolver& solver, bool moved) {
  // One message to every rank (empty ones too): a byte with this rank's rebuild flag, then
  // position, velocity and angular velocity of each ghost it owns there. Both sides know
  // the sizes from the last build, so it is one collective a step.
  const Metered meter(comm_, stats_.step_traffic, stats_.step_seconds, stats_.step_cpu);
  if (solo_) {
    // One rank holds every particle and no rank a ghost: the others never rebuild (they
    // have nothing to build), so the decision is this rank's alone.
    ++stats_.refreshes;
    return moved;
  }
  constexpr std::size_t kRow = 9 * sizeof(double);
  const auto p = static_cast<std::size_t>(comm_.size());
  std::vector<Bytes> send(p);
  std::vector<std::size_t> expect(p);
  std::vector<double> v;
  for (std::size_t r = 0; r < p; ++r) {
    v.clear();
    for (const std::uint32_t i : send_idx_[r]) {
      for (const auto* a :
           {&solver.positions()[i], &solver.velocities()[i], &solver.angular_velocities()[i]}) {
        v.insert(v.end(), {a->x(), a->y(), a->z()});
      }
    }
    const auto* b = reinterpret_cast<const std::byte*>(v.data());
    send[r].reserve(1 + v.size() * sizeof(double));
    send[r].push_back(std::byte{moved ? std::uint8_t{1} : std::uint8_t{0}});
    send[r].insert(send[r].end(), b, b + v.size() * sizeof(double));
    stats_.refresh_bytes += send[r].size();
    expect[r] = 1 + kRow * recv_idx_[r].size();
  }
  const std::vector<Bytes> got = comm_.exchange_known(send, expect);
  bool any = false;
  for (std::size_t r = 0; r < p; ++r) {
    if (got[r].size() != expect[r]) {
      throw std::logic_error("DEM halo: rank " + std::to_string(r) + " sent " +
                             std::to_string(got[r].size()) + " bytes of ghost motion, expected " +
                             std::to_string(expect[r]));
    }
    any = any || got[r][0] != std::byte{0};
    v.resize(9 * recv_idx_[r].size());
    std::memcpy(v.data(), got[r].data() + 1, got[r].size() - 1);
    for (std::size_t k = 0; k < recv_idx_[r].size(); ++k) {
      const double* a = v.data() + 9 * k;
      solver.set_motion(recv_idx_[r][k], vec(a), vec(a + 3), vec(a + 6));
    }
  }
  ++stats_.refreshes;
  return any;
}

double ghost_cutoff(const DemSolver& solver) {
  const DemSettings& s = solver.settings();
  double d = 0.0;
  for (const double di : solver.diameters()) {
    d = std::max(d, di);
  }
  const double skin = s.skin_model == SkinModel::kPerParticle
                          ? 2.0 * std::max(s.skin_max_half, 0.5 * s.skin)
                          : s.skin;
  return d + skin;
}

void decompose(DemSolver& solver, SlabHalo& halo, Communicator& comm) {
  if (comm.size() == 1) {
    return;
  }
  const DemState all = solver.state();
  DemState mine;
  mine.time = all.time;
  mine.wall_names = all.wall_names;
  const auto p = static_cast<std::uint64_t>(comm.size());
  const auto me = static_cast<std::uint64_t>(comm.rank());
  for (std::size_t i = 0; i < all.id.size(); ++i) {
    if (all.id[i] % p != me) {
      continue;
    }
    mine.id.push_back(all.id[i]);
    mine.position.push_back(all.position[i]);
    mine.velocity.push_back(all.velocity[i]);
    mine.angular_velocity.push_back(all.angular_velocity[i]);
    mine.diameter.push_back(all.diameter[i]);
    mine.density.push_back(all.density[i]);
    if (!all.force.empty()) {
      // A restored state: the forces of its last evaluation continue the run (adopt).
      mine.force.push_back(all.force[i]);
      mine.torque.push_back(all.torque[i]);
      mine.wall_force.push_back(all.wall_force[i]);
    }
  }
  // The springs of a restored bed: each goes with its first particle (the first build
  // hands the other particle's rank its copy with the ghosts).
  for (const PairSpring& s : all.pairs) {
    if (s.id_a % p == me) {
      mine.pairs.push_back(s);
    }
  }
  for (const WallSpring& s : all.walls) {
    if (s.id % p == me) {
      mine.walls.push_back(s);
    }
  }
  solver.adopt(mine, std::vector<char>(mine.id.size(), 0));
  solver.set_halo(&halo);
}

DemState gather_state(const DemSolver& solver, Communicator& comm) {
  DemState st = solver.state();
  if (comm.size() == 1) {
    return st;
  }
  const std::vector<char>& ghost = solver.ghosts();
  Parcel mine;
  for (std::size_t i = 0; i < st.id.size(); ++i) {
    if (ghost.empty() || ghost[i] == 0) {
      mine.particles.push_back(record(st, i));
    }
  }
  mine.pairs = pair_records(st.pairs);
  for (const WallSpring& s : st.walls) {
    mine.walls.push_back(wall_record(s));
  }
  const std::vector<Bytes> got = comm.gather(pack(mine));
  DemState out;
  if (comm.rank() != 0) {
    return out;
  }
  Parcel in;
  for (const Bytes& b : got) {
    unpack_into(b, in);
  }
  std::vector<std::pair<ParticleRecord, char>> all;
  for (const ParticleRecord& r : in.particles) {
    all.emplace_back(r, 0);
  }
  std::stable_sort(in.walls.begin(), in.walls.end(),
                   [](const WallRecord& a, const WallRecord& b) { return a.id < b.id; });
  std::vector<char> flags;
  out = local_state(st, all, in.pairs, in.walls, flags);
  out.particle = st.particle;
  out.wall = st.wall;
  out.particle_particle = st.particle_particle;
  out.particle_wall = st.particle_wall;
  out.models = st.models;
  out.builds = st.builds;  // the same on every rank (all rebuild at the same steps)
  return out;
}

}  // namespace wurster::dem::parallel
