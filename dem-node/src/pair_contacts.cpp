#include <algorithm>
#include <cmath>

#include "wurster/dem/dem_solver.hpp"

namespace wurster::dem {

// Pairs listed but not touching: the contact (if any) ended, its springs reset
// (docs/models/contact.md, tangential model step 5); it adds nothing (a stored zero for a
// mixed j, an exact no-op). A pair not live has both at zero already (pair_live_).
[[gnu::always_inline]] inline void DemSolver::end_contacts(const std::uint32_t* apart,
                                                           std::uint32_t count, bool rolling) {
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::uint32_t p = apart[k];
    if (pair_live_[p] == 0) {
      continue;
    }
    pair_live_[p] = 0;
    pair_shear_[p].setZero();
    if (rolling) {
      pair_rolling_[p].setZero();
    }
    const std::uint32_t slot = pair_slot_[p];
    if (slot != kDirect) {
      out_[slot] = PairOut{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    }
  }
}

template <class N, class R>
void DemSolver::pair_pass(std::size_t blk, double dt_history, std::size_t& contacts) {
  const bool damped = is_damped(s_.law.models.damping);
  const bool tangential = is_tangential(s_.law.models.tangential);
  const bool epsd = R::kSpring;
  // Each pair once, by the thread that owns the block of its first particle; i sums its
  // own row at once, what j gets goes to j's accumulator or to out_.
  Eigen::Vector3d no_rolling = Eigen::Vector3d::Zero();
  // Decomposed runs: a contact with a ghost is counted where its first particle is owned.
  const char* ghost = ghost_.empty() ? nullptr : ghost_.data();
  // Batch arrays of the pair loop (one row's pairs, kBatch at a time).
  constexpr std::uint32_t kBatch = 16;
  alignas(16) double bx[kBatch], by[kBatch], bz[kBatch], bd2[kBatch], breach[kBatch], brj[kBatch],
      breff[kBatch], bmeff[kBatch], bdist[kBatch], binv[kBatch], bov[kBatch], bkn[kBatch],
      bkt[kBatch], bfel[kBatch], beta[kBatch], bri[kBatch];
  const Sphere* xr = xr_.data();
  std::uint32_t bp[kBatch], bi[kBatch], bj[kBatch];
  std::uint32_t apart[kBatch];
  // The block's rows are consecutive in the pair list: it is swept in batches of kBatch
  // pairs across row ends (loops of a fixed length, no branch per row), in phases.
  // A1: the distances, from the packed centres and radii (xr_: one load of 32 bytes per
  // partner); the touching pairs' indices are packed into the batch arrays in order (most
  // listed pairs do not touch: the test computes and stores only what it needs, and the
  // touching ones get their differences again in A2, the same operations on the same
  // values).
  // A2: the touching pairs' radii and effective masses, square roots and normal terms,
  // without branches (vectorised, and the roots of different pairs overlap in the
  // pipeline). B: the velocity-dependent rest of the law. Each pair's operations are those
  // of evaluate_contact, and what i gets is added to fc_[i] (zeroed first) in pair order,
  // the sum a loop over i's row gives: the result is bitwise that of one loop over the pairs.
  for (std::uint32_t i = block_start_[blk]; i < block_start_[blk + 1]; ++i) {
    fc_[i].setZero();
    tc_[i].setZero();
  }
  const std::uint32_t pend = row_start_[block_start_[blk + 1]];
  for (std::uint32_t p0 = row_start_[block_start_[blk]]; p0 < pend; p0 += kBatch) {
    const std::uint32_t p1 = std::min<std::uint32_t>(p0 + kBatch, pend);
    std::uint32_t n_touch = 0, n_apart = 0;
    for (std::uint32_t p = p0; p < p1; ++p) {
      const Sphere& a = xr[pair_i_[p]];
      const Sphere& b = xr[pair_j_[p]];
      // The squared distance as Eigen's squaredNorm of x_[i] - x_[j]: (dx^2 + dy^2) + dz^2.
      const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
      const double dist2 = (dx * dx + dy * dy) + dz * dz;
      const double reach = a.r + b.r;
      const bool touching = dist2 < reach * reach;
      bp[n_touch] = p;
      apart[n_apart] = p;
      n_touch += touching ? 1 : 0;
      n_apart += touching ? 0 : 1;
    }
    end_contacts(apart, n_apart, epsd);
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const std::uint32_t p = bp[k];
      const std::uint32_t i = pair_i_[p], j = pair_j_[p];
      const Sphere& a = xr[i];
      const Sphere& b = xr[j];
      bx[k] = a.x - b.x;
      by[k] = a.y - b.y;
      bz[k] = a.z - b.z;
      bd2[k] = (bx[k] * bx[k] + by[k] * by[k]) + bz[k] * bz[k];
      const double ri = a.r, rj = b.r;
      breach[k] = ri + rj;
      bi[k] = i;
      bj[k] = j;
      bri[k] = ri;
      brj[k] = rj;
      // Equal partners (monodisperse beds): R* = R/2 and m* = m/2 without a division.
      breff[k] = ri == rj ? 0.5 * ri : ri * rj / breach[k];
      const double mi = m_[i], mj = m_[j];
      bmeff[k] = mi == mj ? 0.5 * mi : mi * mj / (mi + mj);
    }
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const double dist = std::sqrt(bd2[k]);
      bdist[k] = dist;
      binv[k] = 1.0 / dist;
      // A touching pair by the squared test has reach - dist >= 0 but for round-off.
      bov[k] = std::max(breach[k] - dist, 0.0);
    }
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const NormalTerms nt = normal_terms<N>(bov[k], breff[k], bmeff[k], pp_, damped);
      bkn[k] = nt.k_n;
      bkt[k] = nt.k_t;
      bfel[k] = nt.f_el;
      beta[k] = nt.eta_n;
    }
    for (std::uint32_t k = 0; k < n_touch; ++k) {
      const std::uint32_t p = bp[k], i = bi[k], j = bj[k];
      const double ri = bri[k], rj = brj[k];
      ContactKinematics c;
      // Coincident centres have no normal: pick +z rather than divide by zero.
      c.n = bdist[k] > 0.0 ? Eigen::Vector3d(Eigen::Vector3d(bx[k], by[k], bz[k]) * binv[k])
                           : Eigen::Vector3d::UnitZ();
      c.overlap = bov[k];
      contacts += c.overlap > 0.0 && (ghost == nullptr || ghost[i] == 0) ? 1 : 0;
      c.v_rel = v_[i] - v_[j] - (ri * w_[i] + rj * w_[j]).cross(c.n);
      c.w_rel = w_[i] - w_[j];
      c.r_eff = breff[k];
      c.m_eff = bmeff[k];
      c.r_i = ri;
      c.r_j = rj;
      const NormalTerms terms{bkn[k], bkt[k], bfel[k], beta[k]};
      const ContactResult o =
          contact_response<N, R>(c, terms, pp_, tangential, dt_history, pair_shear_[p],
                                 epsd ? pair_rolling_[p] : no_rolling);
      fc_[i] += o.force;
      tc_[i] += o.torque_i;
      pair_live_[p] = 1;
      const std::uint32_t slot = pair_slot_[p];
      if (slot == kDirect) {
        gf_[j] -= o.force;
        gt_[j] += o.torque_j;
      } else {
        out_[slot] = PairOut{o.force, o.torque_j};
      }
    }
  }
}

// pair_pass for every (normal, rolling) pair of the type lists (contact_model_list.hpp),
// which DemSolver::steps (integrator.cpp) dispatches to: taking the addresses instantiates
// them here, in this emitted function.
std::size_t DemSolver::instantiate_pair_passes(std::vector<PairPassFn>& out) {
  for_each_normal_rolling([&]<class N, class R>() { out.push_back(&DemSolver::pair_pass<N, R>); });
  return out.size();
}

}  // namespace wurster::dem
