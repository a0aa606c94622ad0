#pragma once
// The registration of the gas-solver backends (cfd.backend): name, one-line doc, parameter
// block and what each supports. Standard library only and header-only, so that the config
// schema (libs/runconfig) offers the same names, and reads what a backend supports, without
// linking cfd-node (like libs/contact_models). The factories are called only
// by cfd-node (register_builtin_backends, backend.hpp).
//
// Adding a gas backend (docs/architecture.md, "Adding a gas backend"): its own files (a
// Backend, backend.hpp, with its create_backend), its entry in visit_backends() below, its
// parameter block in libs/runconfig/src/cfd_schema.cpp, and its regression entry in
// cfd-node/tests/backend_registry_tests.cpp.

#include <memory>
#include <string>
#include <vector>

namespace wurster::cfd {

/// One registered backend, as the config schema sees it.
struct BackendInfo {
  std::string name;  ///< the value of cfd.backend
  std::string doc;   ///< one line: what it solves, with the doc file or paper
  /// Its parameter block: the config keys under this prefix, active only when this backend
  /// is chosen (declared in libs/runconfig/src/cfd_schema.cpp).
  std::string keys;
  /// The config key of its thread count, or "" when it runs on one thread. With
  /// run.scheme parallel the DEM and this backend run at the same time, so the schema
  /// splits the cores between dem.threads and this key unless the file sets either.
  std::string threads_key;
};

class Backend;            // backend.hpp
class PrescribedBackend;  // backend.hpp
class FvBackend;          // fv_backend.hpp

/// Factories, one per backend, chosen by the type of the (null) tag; defined in the
/// backend's own file.
[[nodiscard]] std::unique_ptr<Backend> create_backend(const PrescribedBackend* tag);
[[nodiscard]] std::unique_ptr<Backend> create_backend(const FvBackend* tag);

/// Calls visit(info, tag) for every backend, in order (the first is the default); tag is a
/// null pointer of the backend's type, for create_backend. The schema looks at the info
/// only, so it never needs the types or the factories.
template <class Visit>
void visit_backends(Visit&& visit) {
  visit(BackendInfo{"prescribed",
                    "analytic gas field, no solve: uniform velocity, or laminar Hagen-Poiseuille "
                    "pipe flow u_z = 2 U (1 - r^2/R^2), keys cfd.prescribed.* "
                    "(cfd-node/include/wurster/cfd/backend.hpp)",
                    "cfd.prescribed", ""},
        static_cast<const PrescribedBackend*>(nullptr));
  visit(BackendInfo{"fv",
                    "finite-volume solver of the volume-averaged gas equations on the coupling "
                    "grid, keys cfd.fv.* (docs/models/gas.md)",
                    "cfd.fv", "cfd.fv.threads"},
        static_cast<const FvBackend*>(nullptr));
}

/// The backends' infos, in order (built once).
[[nodiscard]] inline const std::vector<BackendInfo>& backend_infos() {
  static const std::vector<BackendInfo> infos = [] {
    std::vector<BackendInfo> out;
    visit_backends([&out](const BackendInfo& info, const auto* /*tag*/) { out.push_back(info); });
    return out;
  }();
  return infos;
}

/// The info of the backend `name`, or nullptr.
[[nodiscard]] inline const BackendInfo* find_backend_info(const std::string& name) {
  for (const auto& info : backend_infos()) {
    if (info.name == name) {
      return &info;
    }
  }
  return nullptr;
}

}  // namespace wurster::cfd
