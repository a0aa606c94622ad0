#pragma once
// The registry of the contact sub-models (normal, damping, tangential, rolling): names,
// docs and the rule for which combinations are valid, generated from the type lists of
// contact_model_list.hpp. Std and Eigen only and in libs/, so that the config schema
// (libs/runconfig) lists and checks the same names as the DEM kernel without linking any
// dem-node library (coupler.links_no_solver_library checks that).
// Each sub-model's physics is in its own header (sub_models/*.hpp); contact_law.hpp in
// dem-node composes them.

#include <optional>
#include <string>
#include <vector>

#include "wurster/dem/contact_model_list.hpp"

namespace wurster::dem {

/// The four sub-models of a contact law.
struct ContactModels {
  NormalModel normal = HertzNormal::kId;                ///< elastic normal force
  DampingModel damping = TsujiDamping::kId;             ///< dissipation
  TangentialModel tangential = HistoryTangential::kId;  ///< friction
  RollingModel rolling = NoRolling::kId;                ///< rolling resistance
};

/// One registered sub-model: its config name, a one-line doc and its enum value.
struct SubModelInfo {
  std::string name;  ///< name used in the config
  std::string doc;   ///< one-line description with its source
  int value = 0;     ///< its stored id (kId of its header, cast to int)
};

/// Which of the four slots a sub-model fills.
enum class SubModelKind { kNormal, kDamping, kTangential, kRolling };

/// Name-to-model table of the contact sub-models.
class ContactModelRegistry {
 public:
  /// Registers a sub-model; throws std::logic_error on a duplicate name (a bug).
  void add(SubModelKind kind, SubModelInfo info);
  /// Registered sub-models of one kind, in order of registration.
  [[nodiscard]] const std::vector<SubModelInfo>& models(SubModelKind kind) const;
  /// Names of one kind, in order of registration.
  [[nodiscard]] std::vector<std::string> names(SubModelKind kind) const;
  /// The sub-model of that kind and name, or nullopt.
  [[nodiscard]] std::optional<SubModelInfo> find(SubModelKind kind, const std::string& name) const;

 private:
  std::vector<SubModelInfo> models_[4];
};

/// Fills a registry with the sub-models of the type lists (contact_model_list.hpp).
void register_builtin_contact_models(ContactModelRegistry& registry);

/// The built-in registry (built once, thread-safe static).
[[nodiscard]] const ContactModelRegistry& builtin_contact_models();

/// Config key of each slot, e.g. "dem.contact.damping".
[[nodiscard]] const char* contact_model_key(SubModelKind kind);

/// Resolves four names to models and checks the combination. Throws std::invalid_argument
/// whose message starts with the offending key, names the value and the valid options, e.g.
/// "dem.contact.damping: 'tsuji' does not apply to dem.contact.normal 'linear'; valid: ...".
[[nodiscard]] ContactModels resolve_contact_models(const std::string& normal,
                                                   const std::string& damping,
                                                   const std::string& tangential,
                                                   const std::string& rolling);

/// Whether the damping model of that id has a coefficient calibrated to e (false if unknown).
[[nodiscard]] bool is_damped(DampingModel damping);
/// Whether the tangential model of that id exerts a force (false if unknown).
[[nodiscard]] bool is_tangential(TangentialModel tangential);
/// Whether the rolling model of that id exerts a torque (false if unknown).
[[nodiscard]] bool is_active_rolling(RollingModel rolling);
/// Whether the rolling model of that id stores a spring per contact (false if unknown).
[[nodiscard]] bool has_rolling_spring(RollingModel rolling);
/// Whether all four ids are registered (a bed file of a newer build may hold others).
[[nodiscard]] bool are_registered(const ContactModels& models);

}  // namespace wurster::dem
