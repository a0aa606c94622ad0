#pragma once
// Stateless drag kernels behind the registered laws (docs/models/drag.md).
//
// Every law kernel returns k = K_p / V_p = beta / phi  [kg m^-3 s^-1], the drag per unit
// particle volume and unit slip. From it, under model A (docs/models/drag.md, conventions),
//     beta = phi k,    K_p = V_p k.
// Working with k instead of beta avoids the 0/0 of K_p = beta V_p / phi at phi -> 0: every
// law below has beta proportional to phi, so k stays finite and tends to the single-particle
// value at eps = 1. The kernels are also written so that w = 0 is exact (no Re^-0.343 or
// 1/Re): each singular factor is multiplied out analytically, which gives the w -> 0 limit
// without a floor.
//
// Kernels taking a DragInput assume it has passed validate(); they do not check it.
//
// Not provided: the BVK polydisperse correction (docs/models/drag.md, Beetstra). The three
// implementations we know of apply P_i = eps y_i + phi y_i^2 + 0.064 eps y_i^3 differently; two of
// them, as they are usually written, do not reduce to the monodisperse law at y_i = 1 (factors 1 +
// 0.064 eps and 1.064), and the paper and its erratum could not be read. The cell-force check
// (forces sum to -grad p V_cell) holds for any per-particle form under model A once beta_cell = sum
// K_p / V_cell, so it cannot pick one. Batches here are monodisperse: use beetstra.

#include <numbers>
#include <span>

#include "wurster/drag/drag_law.hpp"

namespace wurster::drag {

/// Throws std::invalid_argument naming the first input outside its domain and its value:
/// gas_fraction in (0, 1], diameter > 0, gas_density > 0, gas_viscosity > 0,
/// slip_speed >= 0; all finite.
void validate(const DragInput& in);
/// validate() of every input, in order: throws what it throws for the first one outside
/// its domain. The common case (all valid) is one branch-free pass.
void validate(std::span<const DragInput> in);

/// V_p = pi d^3 / 6.
[[nodiscard]] inline double particle_volume(double diameter) {
  return std::numbers::pi * diameter * diameter * diameter / 6.0;
}
/// Re_i = rho d w / mu (interstitial, no voidage).
[[nodiscard]] double reynolds_interstitial(const DragInput& in);
/// Re_s = eps rho d w / mu (superficial).
[[nodiscard]] double reynolds_superficial(const DragInput& in);
/// beta = phi k and K_p = V_p k (model A) from k = K_p / V_p and V_p (inline: the coupler's
/// batch loop calls it per particle).
[[nodiscard]] inline DragResult result_from_k(const DragInput& in, double k, double vp) {
  const double phi = 1.0 - in.gas_fraction;
  return DragResult{phi * k, vp * k};
}
/// The same with vp = particle_volume(in.diameter).
[[nodiscard]] inline DragResult result_from_k(const DragInput& in, double k) {
  return result_from_k(in, k, particle_volume(in.diameter));
}

/// Single-sphere C_D used inside a voidage law.
enum class SingleSphereCd {
  dallavalle,  ///< (0.63 + 4.8 / sqrt(Re))^2, docs/models/drag.md, single-sphere drag coefficients
  schiller_naumann,  ///< 24/Re (1 + 0.15 Re^0.687), 0.44 above Re = 1000, docs/models/drag.md,
                     ///< single-sphere drag coefficients
};

namespace kernel {

// ---- single-sphere coefficients, written as C_D Re (finite at Re = 0) ----------------

/// Schiller & Naumann (1933), docs/models/drag.md, single-sphere drag coefficients: C_D Re / 24 = 1
/// + 0.15 Re^0.687 for Re <= 1000, 0.44 Re / 24 above. Re >= 0.
[[nodiscard]] double schiller_naumann_cd_re_over_24(double re);
/// Dallavalle (1948), docs/models/drag.md, single-sphere drag coefficients: C_D Re = (0.63 sqrt(Re)
/// + 4.8)^2. Re >= 0.
[[nodiscard]] double dallavalle_cd_re(double re);
/// C_D Re for the chosen single-sphere law.
[[nodiscard]] double cd_re(SingleSphereCd law, double re);

// ---- laws: each returns k = K_p / V_p = beta / phi -------------------------------------

/// Single sphere, no voidage (docs/models/drag.md, single-sphere drag coefficients): k = 18 mu /
/// d^2 (C_D Re_i / 24).
[[nodiscard]] double schiller_naumann(const DragInput& in);
/// Ergun (1952), docs/models/drag.md, Ergun: k = 150 phi mu / (eps (psi d)^2) + 1.75 rho w / (psi
/// d). psi = sphericity (1 for spheres; d -> psi d as in [CFDEM] GidaspowDrag and
/// docs/models/gas.md, Wen-Yu U_mf).
[[nodiscard]] double ergun(const DragInput& in, double sphericity = 1.0);
/// Wen & Yu (1966), docs/models/drag.md, Wen-Yu: k = 18 mu / d^2 (C_D Re_s / 24) eps^-2.65.
[[nodiscard]] double wen_yu(const DragInput& in);
/// MFiX arctan blend weight of docs/models/drag.md, Gidaspow: psi = arctan(262.5 (eps - eps_sw)) /
/// pi + 0.5.
[[nodiscard]] double gidaspow_blend_weight(double gas_fraction, double switch_gas_fraction);
/// Gidaspow (1994), docs/models/drag.md, Gidaspow: Ergun for eps <= eps_sw, Wen-Yu above; with
/// blend, (1 - psi) Ergun + psi Wen-Yu. The sphericity enters the Ergun branch only ([CFDEM]).
[[nodiscard]] double gidaspow(const DragInput& in, double switch_gas_fraction, bool blend,
                              double sphericity = 1.0);
/// "Min" of the reference study, docs/models/drag.md, Min: min(Ergun, Wen-Yu).
[[nodiscard]] double min_ergun_wen_yu(const DragInput& in);
/// Syamlal & O'Brien terminal-velocity ratio V_r (docs/models/drag.md, Syamlal-O'Brien), Re_i >= 0:
/// A = eps^4.14, B = c1 eps^1.28 (eps <= 0.85) or eps^d1 (eps > 0.85).
[[nodiscard]] double syamlal_obrien_vr(double gas_fraction, double re_i, double c1 = 0.8,
                                       double d1 = 2.65);
/// Syamlal & O'Brien (1987/88), docs/models/drag.md, Syamlal-O'Brien, rewritten as
/// k = (3/4) eps mu / (V_r^2 d^2) (0.63 sqrt(Re_i) + 4.8 sqrt(V_r))^2.
[[nodiscard]] double syamlal_obrien(const DragInput& in, double c1 = 0.8, double d1 = 2.65);
/// Di Felice (1994) exponent, docs/models/drag.md, Di Felice: chi = 3.7 - 0.65 exp(-(1.5 - log10
/// Re_s)^2 / 2); chi(0) = 3.7 (the limit).
[[nodiscard]] double di_felice_chi(double re_s);
/// Di Felice force law with a given exponent, docs/models/drag.md, Di Felice:
/// k = (3/4) (C_D Re_s) mu eps^(1 - chi) / d^2.
[[nodiscard]] double di_felice_with_chi(const DragInput& in, double chi, SingleSphereCd cd);
/// Di Felice (1994), docs/models/drag.md, Di Felice, chi from di_felice_chi(Re_s).
[[nodiscard]] double di_felice(const DragInput& in, SingleSphereCd cd = SingleSphereCd::dallavalle);
/// Koch & Hill (2001) normalised force F0 + F3 Re_s / 2 (docs/models/drag.md, Koch-Hill), f = 3 pi
/// mu d eps^2 F w.
[[nodiscard]] double koch_hill_f(double phi, double re_s);
/// Koch & Hill (2001), docs/models/drag.md, Koch-Hill: k = 18 mu eps^2 F / d^2.
[[nodiscard]] double koch_hill(const DragInput& in);
/// Hill-Koch-Ladd piecewise F of Benyahia et al. (2006), docs/models/drag.md, Hill-Koch-Ladd, with
/// the radius-based Re = eps rho d w / (2 mu); f = 3 pi mu d eps^2 F w.
[[nodiscard]] double hill_koch_ladd_f(double phi, double re_radius);
/// Hill-Koch-Ladd (Benyahia 2006), docs/models/drag.md, Hill-Koch-Ladd: k = 18 mu eps^2 F / d^2.
[[nodiscard]] double hill_koch_ladd(const DragInput& in);
/// Beetstra, van der Hoef & Kuipers (2007) monodisperse F (docs/models/drag.md, Beetstra), f = 3 pi
/// mu d eps F w.
[[nodiscard]] double beetstra_f(double phi, double re_s);
/// BVK (2007), docs/models/drag.md, Beetstra: k = 18 mu eps F / d^2.
[[nodiscard]] double beetstra(const DragInput& in);
/// Tang et al. (2015) F (docs/models/drag.md, Tang), f = 3 pi mu d eps F w.
[[nodiscard]] double tang_f(double phi, double re_s);
/// Tang et al. (2015), docs/models/drag.md, Tang: k = 18 mu eps F / d^2.
[[nodiscard]] double tang(const DragInput& in);

}  // namespace kernel
}  // namespace wurster::drag
