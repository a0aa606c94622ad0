#pragma once
// What the fv benches (fv_cavity_bench, fv_coater_bench) share: wall and process-CPU time
// of one timed call, and the "summary: key value ..." line their run scripts parse
// (run-coater-bench.sh, run-openfoam-comparison.sh).
#include <time.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace wurster::cfd::bench {

/// CPU seconds of the whole process (every thread) so far.
inline double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Wall and process-CPU seconds of one call.
struct Timed {
  double wall = 0.0;
  double cpu = 0.0;
};

template <class F>
Timed time_call(F&& f) {
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  f();
  Timed t;
  t.cpu = cpu_seconds() - c0;
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return t;
}

/// The summary line: pairs added in order, printed as "summary: k1 v1 k2 v2 ...".
class Summary {
 public:
  void add(const std::string& key, const std::string& value) { items_.emplace_back(key, value); }
  void add(const std::string& key, double value, const char* format) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, value);
    add(key, std::string(buf));
  }
  void add(const std::string& key, long value) { add(key, std::to_string(value)); }
  void print() const {
    std::printf("summary:");
    for (const auto& [k, v] : items_) std::printf(" %s %s", k.c_str(), v.c_str());
    std::printf("\n");
  }

 private:
  std::vector<std::pair<std::string, std::string>> items_;
};

}  // namespace wurster::cfd::bench
