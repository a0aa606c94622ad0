#pragma once
// The registration of the contact sub-models: one type list per slot, in the order the
// config lists them. A sub-model is a type in its own header (sub_models/*.hpp) with its
// stored id (kId), config name (kName), one-line doc (kDoc) and its physics; adding one is
// its header, one line here and its regression entry (dem-node/tests/contact_model_tests.cpp).
// The registry (names, docs, combination rules), the kernel's compile-time dispatch and
// the instantiations of its passes are generated from these lists. Std and Eigen only.

#include <cstddef>

#include "wurster/dem/sub_models/cdt.hpp"
#include "wurster/dem/sub_models/epsd.hpp"
#include "wurster/dem/sub_models/frictionless.hpp"
#include "wurster/dem/sub_models/hertz.hpp"
#include "wurster/dem/sub_models/history.hpp"
#include "wurster/dem/sub_models/linear.hpp"
#include "wurster/dem/sub_models/linear_viscous.hpp"
#include "wurster/dem/sub_models/no_damping.hpp"
#include "wurster/dem/sub_models/no_rolling.hpp"
#include "wurster/dem/sub_models/tsuji.hpp"

namespace wurster::dem {

/// A list of types.
template <class... T>
struct TypeList {};

using NormalModels = TypeList<HertzNormal, LinearNormal>;
using DampingModels = TypeList<TsujiDamping, LinearViscousDamping, NoDamping>;
using TangentialModels = TypeList<HistoryTangential, NoTangential>;
using RollingModels = TypeList<NoRolling, CdtRolling, EpsdRolling>;

/// Calls f.template operator()<T>() for each T of the list, in order.
template <class... T, class F>
constexpr void for_each_type(TypeList<T...> /*list*/, F&& f) {
  (f.template operator()<T>(), ...);
}

/// True when no two types of the list have the same kId.
template <class... T>
constexpr bool ids_unique(TypeList<T...> /*list*/) {
  constexpr int ids[] = {static_cast<int>(T::kId)...};
  for (std::size_t a = 0; a < sizeof...(T); ++a) {
    for (std::size_t b = a + 1; b < sizeof...(T); ++b) {
      if (ids[a] == ids[b]) {
        return false;
      }
    }
  }
  return true;
}
static_assert(ids_unique(NormalModels{}), "two normal models have the same kId");
static_assert(ids_unique(DampingModels{}), "two damping models have the same kId");
static_assert(ids_unique(TangentialModels{}), "two tangential models have the same kId");
static_assert(ids_unique(RollingModels{}), "two rolling models have the same kId");

/// Calls f.template operator()<N, R>() with the normal model type N of id `normal` and the
/// rolling model type R of id `rolling` (nothing if either is not registered): the one
/// run-time choice of the kernel's template passes, made once per block of steps.
template <class F>
void dispatch_normal_rolling(NormalModel normal, RollingModel rolling, F&& f) {
  for_each_type(NormalModels{}, [&]<class N>() {
    if (normal == N::kId) {
      for_each_type(RollingModels{}, [&]<class R>() {
        if (rolling == R::kId) {
          f.template operator()<N, R>();
        }
      });
    }
  });
}

/// Calls f.template operator()<N, R>() for every (normal, rolling) pair of the lists.
template <class F>
void for_each_normal_rolling(F&& f) {
  for_each_type(NormalModels{}, [&]<class N>() {
    for_each_type(RollingModels{}, [&]<class R>() { f.template operator()<N, R>(); });
  });
}

}  // namespace wurster::dem
