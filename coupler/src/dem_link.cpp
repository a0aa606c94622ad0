#include "wurster/coupler/dem_link.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "wurster/coupler/rank_replies.hpp"
#include "wurster/coupler/run_failure.hpp"

namespace wurster::coupler {

namespace {

// The name of DEM rank r in messages.
std::string rank_name(std::size_t r) { return "dem-node rank " + std::to_string(r); }

}  // namespace

v1::ParticleState DemLink::start(std::vector<v1::ParticleState> ready) {
  if (ready.size() == 1) {
    return std::move(ready[0]);
  }
  last_ = std::move(ready);
  std::vector<const v1::ParticleState*> motion;
  for (const auto& s : last_) motion.push_back(&s);
  return unite(motion, 0);
}

std::span<double> DemLink::force_room(std::size_t n) {
  if (ranks() == 1) {
    return session_.place(v1::ROLE_DEM, 0, "dem_advance.force", 3 * n);
  }
  force_.resize(3 * n);
  return force_;
}

void DemLink::send(v1::Envelope request) {
  if (ranks() == 1) {
    session_.send(v1::ROLE_DEM, 0, std::move(request));
    return;
  }
  auto* whole = request.mutable_dem_advance();
  if (whole->count() != owner_.size() || !whole->ids_as_last_state()) {
    throw std::logic_error("DemLink::send: a request for " + std::to_string(whole->count()) +
                           " particles in the order of the last state, which had " +
                           std::to_string(owner_.size()));
  }
  google::protobuf::RepeatedField<double> end;
  end.Swap(whole->mutable_force_end());  // dealt out below; the rest is every rank's
  const bool with_end = !end.empty();
  for (std::uint32_t r = 0; r < ranks(); ++r) {
    const std::vector<std::uint32_t>& slots = slot_[r];
    v1::Envelope env = request;
    auto* da = env.mutable_dem_advance();
    da->set_count(static_cast<std::uint32_t>(slots.size()));
    const std::span<double> f =
        session_.place(v1::ROLE_DEM, r, "dem_advance.force", 3 * slots.size());
    for (std::size_t l = 0; l < slots.size(); ++l) {
      std::copy_n(force_.data() + 3 * std::size_t{slots[l]}, 3, f.data() + 3 * l);
    }
    if (with_end) {
      da->mutable_force_end()->Reserve(static_cast<int>(3 * slots.size()));
      for (const std::uint32_t u : slots) {
        for (int d = 0; d < 3; ++d) da->add_force_end(end.Get(static_cast<int>(3 * u) + d));
      }
    }
    session_.send(v1::ROLE_DEM, r, std::move(env));
  }
}

v1::Envelope DemLink::merge(std::vector<v1::Envelope> replies) {
  if (replies.size() == 1) {
    return std::move(replies[0]);
  }
  const std::uint64_t step = replies[0].step();
  std::vector<const v1::ParticleState*> motion;
  for (std::size_t r = 0; r < replies.size(); ++r) {
    v1::ParticleState& s = *replies[r].mutable_particle_state();
    v1::ParticleState& last = last_[r];
    if (s.properties_unchanged()) {
      if (last.count() != s.count()) {
        throw RunFailure{rank_name(r), step,
                         "particle_state.properties_unchanged is set for " +
                             std::to_string(s.count()) + " particles, but its previous state had " +
                             std::to_string(last.count()),
                         kFailure};
      }
    } else {
      // Its particles changed (migration): its ids are its set from now on.
      last.set_count(s.count());
      last.mutable_id()->Swap(s.mutable_id());
      last.mutable_diameter()->Swap(s.mutable_diameter());
      last.mutable_density()->Swap(s.mutable_density());
    }
    motion.push_back(&s);
  }
  v1::Envelope out = slowest_rank_header(replies, v1::ROLE_DEM);
  *out.mutable_particle_state() = unite(motion, step);
  return out;
}

v1::ParticleState DemLink::unite(const std::vector<const v1::ParticleState*>& motion,
                                 std::uint64_t step) {
  const std::size_t p = motion.size();
  std::size_t n = 0;
  bool spin = true;
  for (std::size_t r = 0; r < p; ++r) {
    const v1::ParticleState& ids = last_[r];
    for (int k = 1; k < ids.id_size(); ++k) {
      if (ids.id(k) <= ids.id(k - 1)) {
        throw RunFailure{rank_name(r), step,
                         "particle_state.id: its ids are not increasing (id " +
                             std::to_string(ids.id(k)) + " after " + std::to_string(ids.id(k - 1)) +
                             "); each DEM rank sends its particles in increasing id",
                         kFailure};
      }
    }
    n += ids.count();
    spin = spin && motion[r]->angular_velocity_size() > 0;
  }
  // Merge of p increasing lists (p is a few ranks: a linear scan of the heads).
  std::vector<int> head(p, 0);
  owner_.resize(n);
  slot_.assign(p, {});
  for (std::size_t r = 0; r < p; ++r) slot_[r].resize(last_[r].count());
  v1::ParticleState u;
  u.set_count(static_cast<std::uint32_t>(n));
  auto* id = u.mutable_id();
  id->Reserve(static_cast<int>(n));
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t best = p;
    std::uint64_t lowest = std::numeric_limits<std::uint64_t>::max();
    for (std::size_t r = 0; r < p; ++r) {
      if (head[r] < last_[r].id_size() && (best == p || last_[r].id(head[r]) < lowest)) {
        lowest = last_[r].id(head[r]);
        best = r;
      }
    }
    if (k > 0 && id->Get(static_cast<int>(k - 1)) == lowest) {
      throw RunFailure{rank_name(best), step,
                       "particle_state.id: particle " + std::to_string(lowest) +
                           " is sent by two DEM ranks (each particle has one owner)",
                       kFailure};
    }
    id->Add(lowest);
    owner_[k] = {static_cast<std::uint32_t>(best), static_cast<std::uint32_t>(head[best])};
    slot_[best][static_cast<std::size_t>(head[best])] = static_cast<std::uint32_t>(k);
    ++head[best];
  }
  auto gather = [&](auto get, auto* field, int width) {
    field->Reserve(static_cast<int>(width * n));
    for (const auto& [r, l] : owner_) {
      for (int d = 0; d < width; ++d) field->Add(get(r, static_cast<int>(width * l) + d));
    }
  };
  gather([&](std::uint32_t r, int i) { return motion[r]->position(i); }, u.mutable_position(), 3);
  gather([&](std::uint32_t r, int i) { return motion[r]->velocity(i); }, u.mutable_velocity(), 3);
  gather([&](std::uint32_t r, int i) { return last_[r].diameter(i); }, u.mutable_diameter(), 1);
  gather([&](std::uint32_t r, int i) { return last_[r].density(i); }, u.mutable_density(), 1);
  if (spin) {
    gather([&](std::uint32_t r, int i) { return motion[r]->angular_velocity(i); },
           u.mutable_angular_velocity(), 3);
  }
  return u;
}

}  // namespace wurster::coupler
