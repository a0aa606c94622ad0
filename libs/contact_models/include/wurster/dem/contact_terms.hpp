#pragma once
// What every contact sub-model (sub_models/*.hpp) works with: the slot ids, the precomputed
// pair of materials, the kinematics of one contact and what a normal model returns. Eigen
// and std only.
//
// Conventions: n is the unit normal from j to i; overlap delta > 0; v_rel is the velocity
// of i's contact point minus j's, v_rel = v_i - v_j - (R_i w_i + R_j w_j) x n (the contact
// point of i is at -R_i n from its centre); the returned force acts on i (j gets -force).

#include <Eigen/Core>

namespace wurster::dem {

// The id of a sub-model in its slot. Each model fixes its own (kId in its header, stored in
// bed files, so never renumbered); the ids of a slot are checked unique at compile time
// (contact_model_list.hpp).
/// Normal elastic force.
enum class NormalModel : int {};
/// Normal (and tangential) dissipation.
enum class DampingModel : int {};
/// Tangential force.
enum class TangentialModel : int {};
/// Rolling resistance torque.
enum class RollingModel : int {};

/// Everything the contact law needs for one pair of materials, precomputed.
struct MaterialPair {
  double e_eff = 0.0;             ///< E*, Pa (docs/models/contact.md, effective properties)
  double g_eff = 0.0;             ///< G*, Pa (docs/models/contact.md, effective properties)
  double damping_coeff = 0.0;     ///< alpha (tsuji) or 2|ln e|/sqrt(ln^2 e + pi^2) (linear_viscous)
  double friction = 0.0;          ///< mu_s
  double rolling_friction = 0.0;  ///< mu_r
  double linear_kn = 0.0;         ///< k_n of the linear model, N/m
  double linear_kt_ratio = 0.0;   ///< k_t / k_n of the linear model
  // Derived once (make_material_pair) so the contact loop has no constant sqrt/pow:
  double hertz_kn = 0.0;  ///< 4/3 E*: Hertz k_n = hertz_kn sqrt(R* delta), Pa
  double hertz_kt = 0.0;  ///< 8 G*: Mindlin k_t = hertz_kt sqrt(R* delta), Pa
  /// sqrt(k_t / S_n), S_n the tangent normal stiffness (the normal model's
  /// tangential_damping_ratio); gamma_t = gamma_n x this.
  double tangential_damping_ratio = 0.0;
};

/// Geometry and kinematics of one contact.
struct ContactKinematics {
  Eigen::Vector3d n;      ///< unit normal from j to i
  double overlap = 0.0;   ///< delta > 0, m
  Eigen::Vector3d v_rel;  ///< contact-point velocity of i relative to j, m/s
  Eigen::Vector3d w_rel;  ///< w_i - w_j, rad/s (rolling)
  double r_eff = 0.0;     ///< R*, m
  double m_eff = 0.0;     ///< m*, kg
  double r_i = 0.0;       ///< lever arm of i (its radius), m
  double r_j = 0.0;       ///< lever arm of j (its radius; 0 for a wall), m
};

/// Force on i and torques on i and j of one contact.
struct ContactResult {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< on i, N (j gets -force)
  Eigen::Vector3d torque_i = Eigen::Vector3d::Zero();  ///< on i, N m
  Eigen::Vector3d torque_j = Eigen::Vector3d::Zero();  ///< on j, N m
  double overlap = 0.0;  ///< delta of the contact (0: not touching), m
};

/// The normal stiffnesses and damping of one contact, which depend on the overlap and the
/// pair only (not on the velocities): computed apart so the particle loop can evaluate
/// them for a batch of pairs first (their square roots then overlap in the pipeline).
struct NormalTerms {
  double k_n = 0.0;    ///< secant normal stiffness F_el / delta, N/m
  double k_t = 0.0;    ///< tangential stiffness, N/m
  double f_el = 0.0;   ///< elastic normal force, N
  double eta_n = 0.0;  ///< normal damping coefficient, kg/s
};

}  // namespace wurster::dem
