#pragma once
// Names of the contact sub-models (normal, damping, tangential, rolling) and the rule for
// which combinations are valid. Standard library only and in libs/, so that the config
// schema (libs/runconfig) lists and checks the same names as the DEM kernel without
// linking any dem-node library (coupler.links_no_solver_library checks that).
// The physics of each sub-model is in contact_law.hpp.

#include <optional>
#include <string>
#include <vector>

namespace wurster::dem {

/// Normal elastic force.
enum class NormalModel { kHertz, kLinear };
/// Normal (and tangential) dissipation.
enum class DampingModel { kNone, kTsuji, kLinearViscous };
/// Tangential force.
enum class TangentialModel { kNone, kHistory };
/// Rolling resistance torque.
enum class RollingModel { kNone, kCdt, kEpsd };

/// The four sub-models of a contact law.
struct ContactModels {
  NormalModel normal = NormalModel::kHertz;                ///< elastic normal force
  DampingModel damping = DampingModel::kTsuji;             ///< dissipation
  TangentialModel tangential = TangentialModel::kHistory;  ///< friction
  RollingModel rolling = RollingModel::kNone;              ///< rolling resistance
};

/// One registered sub-model: its config name, a one-line doc and its enum value.
struct SubModelInfo {
  std::string name;  ///< name used in the config
  std::string doc;   ///< one-line description with its source
  int value = 0;     ///< the enum value (cast of NormalModel, DampingModel, ...)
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

/// Fills a registry with the built-in sub-models.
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

}  // namespace wurster::dem
