#include "wurster/coupler/coupling_scheme.hpp"

#include <stdexcept>

namespace wurster::coupler {

bool take_particle_state(StepIo& io, v1::Envelope& dem_reply) {
  return complete_state(*dem_reply.mutable_particle_state(), io.particles, dem_reply.step());
}

void SchemeRegistry::add(Entry entry) {
  if (find(entry.name) != nullptr) {
    throw std::logic_error("coupling scheme registered twice: " + entry.name);
  }
  entries_.push_back(std::move(entry));
}

const SchemeRegistry::Entry* SchemeRegistry::find(const std::string& name) const {
  for (const auto& e : entries_) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string SchemeRegistry::names() const {
  std::string out;
  for (const auto& e : entries_) out += (out.empty() ? "" : ", ") + e.name;
  return out;
}

std::unique_ptr<CouplingScheme> SchemeRegistry::create(const std::string& name) const {
  const Entry* e = find(name);
  if (e == nullptr) {
    throw std::invalid_argument("run.scheme: unknown coupling scheme '" + name +
                                "'; valid: " + names());
  }
  return e->factory();
}

void register_builtin_schemes(SchemeRegistry& registry) {
  registry.add(sequential_scheme());
  registry.add(parallel_scheme());
}

}  // namespace wurster::coupler
