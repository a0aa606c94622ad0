// Fuzz target: a run config (YAML text) through the run schema, as `wurster check` and every
// node read it (libs/config parse + libs/runconfig implied values and cross-key checks).
// A bad input must end in config::ConfigError; anything else escaping, a crash, a hang or a
// sanitizer report is a bug. An accepted config must also survive its own resolved YAML
// (to_yaml() parsed again gives the same text: schema.hpp promises an equal Config), which
// is how the coupler sends it to the nodes in Welcome.
//
// Run in an empty working folder: `extends:` paths are read relative to it.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "wurster/config/schema.hpp"
#include "wurster/runconfig/run_schema.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string resolved;
  try {
    resolved = wurster::runconfig::parse_run_config(text, "<fuzz>").to_yaml();
  } catch (const wurster::config::ConfigError&) {
    return 0;  // refused with a message naming the key: what bad input should get
  }
  try {
    const std::string again =
        wurster::runconfig::parse_run_config(resolved, "<resolved>").to_yaml();
    if (again != resolved) {
      std::fprintf(stderr, "resolved YAML does not round-trip:\n%s\n---\n%s\n", resolved.c_str(),
                   again.c_str());
      std::abort();
    }
  } catch (const wurster::config::ConfigError& e) {
    std::fprintf(stderr, "accepted config, but its resolved YAML is refused: %s\n%s\n", e.what(),
                 resolved.c_str());
    std::abort();
  }
  return 0;
}
