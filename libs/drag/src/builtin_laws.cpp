// The built-in drag laws: thin DragLaw wrappers over the kernels, and their registry entries.
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "format.hpp"
#include "wurster/drag/drag_law.hpp"
#include "wurster/drag/kernels.hpp"

namespace wurster::drag {

namespace {

/// Common evaluate(): validate the input, get k = K_p / V_p from the kernel (Law::k_over_vp,
/// called without a virtual dispatch), convert under model A (beta = phi k, K_p = V_p k).
/// evaluate_batch does the same per state, the validation hoisted over the batch.
template <class Law>
class KernelLaw : public DragLaw {
 public:
  [[nodiscard]] DragResult evaluate(const DragInput& in) const final {
    validate(in);
    return result_from_k(in, law().k_over_vp(in));
  }
  void evaluate_batch(std::span<const DragInput> in, std::span<DragResult> out) const final {
    detail::check_batch_sizes(in.size(), out.size());
    validate(in);
    double d_last = -1.0, vp = 0.0;  // V_p of the last diameter (beds are monodisperse)
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (in[i].diameter != d_last) {
        d_last = in[i].diameter;
        vp = particle_volume(d_last);
      }
      out[i] = result_from_k(in[i], law().k_over_vp(in[i]), vp);
    }
  }

 private:
  [[nodiscard]] const Law& law() const { return static_cast<const Law&>(*this); }
};

/// A 0/1 switch stored as a double in the parameter block.
bool flag(const Params& p, const std::string& model, const std::string& key) {
  const double v = p.at(key);
  if (v != 0.0 && v != 1.0) {
    throw std::invalid_argument("drag law '" + model + "' parameter '" + key +
                                "' must be 0 or 1, got " + detail::format_double(v));
  }
  return v == 1.0;
}

class SchillerNaumann final : public KernelLaw<SchillerNaumann> {
 public:
  [[nodiscard]] std::string_view name() const override { return "schiller_naumann"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::schiller_naumann(in); }
};

class Ergun final : public KernelLaw<Ergun> {
 public:
  explicit Ergun(double sphericity) : sphericity_(sphericity) {}
  [[nodiscard]] std::string_view name() const override { return "ergun"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const {
    return kernel::ergun(in, sphericity_);
  }

 private:
  double sphericity_;
};

class WenYu final : public KernelLaw<WenYu> {
 public:
  [[nodiscard]] std::string_view name() const override { return "wen_yu"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::wen_yu(in); }
};

class Gidaspow final : public KernelLaw<Gidaspow> {
 public:
  Gidaspow(double switch_gas_fraction, bool blend, double sphericity)
      : switch_gas_fraction_(switch_gas_fraction), blend_(blend), sphericity_(sphericity) {}
  [[nodiscard]] std::string_view name() const override { return "gidaspow"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const {
    return kernel::gidaspow(in, switch_gas_fraction_, blend_, sphericity_);
  }

 private:
  double switch_gas_fraction_;
  bool blend_;
  double sphericity_;
};

class MinErgunWenYu final : public KernelLaw<MinErgunWenYu> {
 public:
  [[nodiscard]] std::string_view name() const override { return "min"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::min_ergun_wen_yu(in); }
};

class SyamlalOBrien final : public KernelLaw<SyamlalOBrien> {
 public:
  SyamlalOBrien(double c1, double d1) : c1_(c1), d1_(d1) {}
  [[nodiscard]] std::string_view name() const override { return "syamlal_obrien"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const {
    return kernel::syamlal_obrien(in, c1_, d1_);
  }

 private:
  double c1_;
  double d1_;
};

class DiFelice final : public KernelLaw<DiFelice> {
 public:
  explicit DiFelice(SingleSphereCd cd) : cd_(cd) {}
  [[nodiscard]] std::string_view name() const override { return "di_felice"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::di_felice(in, cd_); }

 private:
  SingleSphereCd cd_;
};

class KochHill final : public KernelLaw<KochHill> {
 public:
  [[nodiscard]] std::string_view name() const override { return "koch_hill"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::koch_hill(in); }
};

class HillKochLadd final : public KernelLaw<HillKochLadd> {
 public:
  [[nodiscard]] std::string_view name() const override { return "hill_koch_ladd"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::hill_koch_ladd(in); }
};

class Beetstra final : public KernelLaw<Beetstra> {
 public:
  [[nodiscard]] std::string_view name() const override { return "beetstra"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::beetstra(in); }
};

class Tang final : public KernelLaw<Tang> {
 public:
  [[nodiscard]] std::string_view name() const override { return "tang"; }

  /// k = K_p / V_p (KernelLaw calls it directly).
  [[nodiscard]] double k_over_vp(const DragInput& in) const { return kernel::tang(in); }
};

ParamSpec sphericity_spec(const std::string& where) {
  return {"sphericity",
          1.0,
          "",
          "sphericity psi; d -> psi d in " + where +
              " ([CFDEM] GidaspowDrag 'phi', docs/models/gas.md, Wen-Yu U_mf)",
          0.1,
          1.0};
}

}  // namespace

void register_builtin_drag_laws(DragRegistry& registry) {
  registry.add({"schiller_naumann",
                "Schiller & Naumann (1933) single sphere, docs/models/drag.md, single-sphere drag "
                "coefficients: K_p = 3 pi mu d "
                "(C_D Re/24), C_D = 24/Re (1 + 0.15 Re^0.687), 0.44 above Re = 1000; no "
                "voidage correction; beta = K_p phi / V_p",
                "Re_i = rho d w / mu (interstitial slip, no eps)",
                {},
                [](const Params&) -> std::unique_ptr<DragLaw> {
                  return std::make_unique<SchillerNaumann>();
                }});
  registry.add(
      {"ergun",
       "Ergun (1952), docs/models/drag.md, Ergun: beta = 150 phi^2 mu / (eps d^2) + 1.75 phi rho "
       "w / d",
       "none (no Re; inertial term 1.75 rho w / d, w interstitial)",
       {sphericity_spec("both terms")},
       [](const Params& p) -> std::unique_ptr<DragLaw> {
         return std::make_unique<Ergun>(p.at("sphericity"));
       }});
  registry.add(
      {"wen_yu",
       "Wen & Yu (1966), docs/models/drag.md, Wen-Yu: beta = 3/4 C_D(Re_s) phi eps rho w "
       "eps^-2.65 / d, C_D Schiller-Naumann",
       "Re_s = eps rho d w / mu (superficial)",
       {},
       [](const Params&) -> std::unique_ptr<DragLaw> { return std::make_unique<WenYu>(); }});
  registry.add(
      {"gidaspow",
       "Gidaspow (1994), docs/models/drag.md, Gidaspow: Ergun for eps <= switch, Wen-Yu above; "
       "optional MFiX arctan blend psi = arctan(262.5 (eps - switch))/pi + 0.5",
       "Ergun branch: none; Wen-Yu branch: Re_s = eps rho d w / mu",
       {{"switch_gas_fraction", 0.8, "",
         "gas fraction at which Ergun hands over to Wen-Yu (MFiX/OF/CFDEM default 0.8)", 0.4, 1.0},
        {"blend", 0.0, "", "0: sharp switch; 1: MFiX DRAG_GIDASPOW_BLEND arctan blend", 0.0, 1.0},
        sphericity_spec("the Ergun branch only")},
       [](const Params& p) -> std::unique_ptr<DragLaw> {
         return std::make_unique<Gidaspow>(p.at("switch_gas_fraction"),
                                           flag(p, "gidaspow", "blend"), p.at("sphericity"));
       }});
  registry.add({"min",
                "Min of the reference study, docs/models/drag.md, Min: beta = min(beta_Ergun, "
                "beta_WenYu); unconfirmed elsewhere",
                "Ergun: none; Wen-Yu: Re_s = eps rho d w / mu",
                {},
                [](const Params&) -> std::unique_ptr<DragLaw> {
                  return std::make_unique<MinErgunWenYu>();
                }});
  registry.add({"syamlal_obrien",
                "Syamlal & O'Brien, docs/models/drag.md, Syamlal-O'Brien (MFiX DRAG_SYAM_OBRIEN, "
                "OF SyamlalOBrien): beta = 3/4 "
                "phi eps rho w / (V_r^2 d) (0.63 + 4.8 sqrt(V_r / Re_i))^2",
                "Re_i = rho d w / mu (interstitial)",
                {{"c1", 0.8, "", "B = c1 eps^1.28 for eps <= 0.85 (MFiX drag_c1)", 0.01, 5.0},
                 {"d1", 2.65, "", "B = eps^d1 for eps > 0.85 (MFiX drag_d1)", 0.1, 20.0}},
                [](const Params& p) -> std::unique_ptr<DragLaw> {
                  return std::make_unique<SyamlalOBrien>(p.at("c1"), p.at("d1"));
                }});
  registry.add(
      {"di_felice",
       "Di Felice (1994), docs/models/drag.md, Di Felice: beta = 3/4 C_D phi rho w eps^(2 - chi) / "
       "d, chi = 3.7 "
       "- 0.65 exp(-(1.5 - log10 Re_s)^2 / 2), C_D Dallavalle ([CFDEM])",
       "Re_s = eps rho d w / mu (superficial)",
       {{"cd_schiller_naumann", 0.0, "",
         "0: Dallavalle C_D ([CFDEM] DiFeliceDrag); 1: Schiller-Naumann C_D ([MFiX] "
         "DRAG_DIFELICE)",
         0.0, 1.0}},
       [](const Params& p) -> std::unique_ptr<DragLaw> {
         return std::make_unique<DiFelice>(flag(p, "di_felice", "cd_schiller_naumann")
                                               ? SingleSphereCd::schiller_naumann
                                               : SingleSphereCd::dallavalle);
       }});
  registry.add(
      {"koch_hill",
       "Koch & Hill (2001, Annu. Rev. Fluid Mech. 33:619), docs/models/drag.md, Koch-Hill: beta = "
       "18 mu "
       "eps^2 phi (F0 + F3 Re_s / 2) / d^2 ([CFDEM] KochHillDrag)",
       "Re_s = eps rho d w / mu (the 1/2 converts Koch-Hill's radius-based Re)",
       {},
       [](const Params&) -> std::unique_ptr<DragLaw> { return std::make_unique<KochHill>(); }});
  registry.add(
      {"hill_koch_ladd",
       "Hill-Koch-Ladd, piecewise form of Benyahia et al. (2006, Powder Technol. "
       "162:166), docs/models/drag.md, Hill-Koch-Ladd: beta = 18 mu eps^2 phi F / d^2 ([MFiX] "
       "DRAG_KOCH_HILL)",
       "Re = eps rho d w / (2 mu) (radius-based superficial)",
       {},
       [](const Params&) -> std::unique_ptr<DragLaw> { return std::make_unique<HillKochLadd>(); }});
  registry.add(
      {"beetstra",
       "Beetstra, van der Hoef & Kuipers (2007, AIChE J 53:489) monodisperse, "
       "docs/models/drag.md, Beetstra: beta = 18 mu eps phi F / d^2",
       "Re_s = eps rho d w / mu (superficial)",
       {},
       [](const Params&) -> std::unique_ptr<DragLaw> { return std::make_unique<Beetstra>(); }});
  registry.add(
      {"tang",
       "Tang et al. (2015, AIChE J 61:688), docs/models/drag.md, Tang: beta = 18 mu eps phi F / "
       "d^2 (static arrays)",
       "Re_s = eps rho d w / mu (superficial)",
       {},
       [](const Params&) -> std::unique_ptr<DragLaw> { return std::make_unique<Tang>(); }});
}

}  // namespace wurster::drag
