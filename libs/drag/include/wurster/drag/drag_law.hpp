#pragma once
// Gas-particle drag closures, chosen by name. Depends on the standard library only.
//
// Convention (docs/models/drag.md, conventions, "model A"): the gas momentum equation carries
// -eps grad p, and each particle i feels
//     F_i = -V_p grad p + K_p (u - v_i),   K_p = beta V_p / phi,   phi = 1 - eps,
// where beta [kg m^-3 s^-1] is the interphase momentum-exchange coefficient per unit
// mixture volume and K_p [kg/s] the per-particle coefficient. Laws that are defined per
// particle (single-sphere Schiller-Naumann) give K_p directly and beta = K_p phi / V_p.

#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace wurster::drag {

/// Local state at one particle. All SI.
struct DragInput {
  double gas_fraction = 1.0;   ///< eps, in (0, 1]
  double slip_speed = 0.0;     ///< w = |u - v|, m/s, interstitial gas velocity u
  double diameter = 0.0;       ///< particle diameter d, m
  double gas_density = 0.0;    ///< rho, kg/m3
  double gas_viscosity = 0.0;  ///< mu, Pa s
};

/// Drag coefficients at one state.
struct DragResult {
  double beta = 0.0;  ///< interphase coefficient per mixture volume, kg m^-3 s^-1
  double k_p = 0.0;   ///< per-particle coefficient K_p, kg/s (force = K_p (u - v))
};

/// One model parameter, declared by the model itself.
struct ParamSpec {
  std::string name;          ///< key inside the model's parameter block
  double default_value = 0;  ///< default
  std::string unit;          ///< SI unit or "" if dimensionless
  std::string doc;           ///< one-line documentation
  double min = 0;            ///< inclusive lower bound
  double max = 0;            ///< inclusive upper bound
};

/// A drag closure. Stateless after construction; evaluate is thread-safe.
class DragLaw {
 public:
  virtual ~DragLaw() = default;
  /// Registered name, e.g. "gidaspow".
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Coefficients at one state.
  [[nodiscard]] virtual DragResult evaluate(const DragInput& in) const = 0;
  /// Coefficients at many states (the coupler's per-particle loop): out[i] is bitwise what
  /// evaluate(in[i]) returns. An input outside its domain throws what evaluate throws for
  /// the first such input (in index order); out is then unspecified. in and out differ in
  /// size: std::invalid_argument. This default calls evaluate per state; the built-in laws
  /// check the whole batch first and then evaluate it without a virtual call per state.
  virtual void evaluate_batch(std::span<const DragInput> in, std::span<DragResult> out) const;
};

/// Parameter values by name (missing ones take the declared default).
using Params = std::map<std::string, double>;

/// Name-to-factory registry, filled by register_builtin_drag_laws().
class DragRegistry {
 public:
  using Factory = std::unique_ptr<DragLaw> (*)(const Params&);
  /// Entry for one model.
  struct Entry {
    std::string name;               ///< registered name
    std::string doc;                ///< one line, with the paper and equation
    std::string reynolds;           ///< the Reynolds-number convention it uses
    std::vector<ParamSpec> params;  ///< its parameter block
    Factory factory = nullptr;      ///< builds an instance
  };
  /// Adds a model; a duplicate name is a bug (std::logic_error).
  void add(Entry entry);
  /// Builds a model. Unknown name or parameter, or out-of-range value: throws
  /// std::invalid_argument whose message lists the valid names / parameters / range.
  [[nodiscard]] std::unique_ptr<DragLaw> create(const std::string& name,
                                                const Params& params = {}) const;
  /// All entries in order of registration.
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  /// Entry by name, or nullptr.
  [[nodiscard]] const Entry* find(const std::string& name) const;
  /// Comma-separated list of names (for messages).
  [[nodiscard]] std::string names() const;

 private:
  std::vector<Entry> entries_;
};

/// Registers every built-in law (schiller_naumann first).
void register_builtin_drag_laws(DragRegistry& registry);

/// Schiller-Naumann single-sphere drag coefficient (docs/models/drag.md, single-sphere drag
/// coefficients): C_D = 24/Re (1 + 0.15 Re^0.687) for Re <= 1000, 0.44 above. Re > 0.
[[nodiscard]] double cd_schiller_naumann(double re);

}  // namespace wurster::drag
