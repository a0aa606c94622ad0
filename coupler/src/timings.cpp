// The coupler's timings outside the run loop: the nodes' phase seconds (accumulated, saved
// in checkpoints) and timings.csv.
#include <charconv>
#include <cstdio>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "wurster/coupler/coupler.hpp"

namespace wurster::coupler {

void add_phases(Timings& t, const std::string& role,
                const google::protobuf::Map<std::string, double>& phase_seconds) {
  for (const auto& [name, seconds] : phase_seconds) {
    t.phases[role + "." + name] += seconds;
  }
}

std::string encode_phases(const std::map<std::string, double>& phases) {
  std::string out;
  char buf[32];
  for (const auto& [name, seconds] : phases) {
    std::snprintf(buf, sizeof buf, "%.17g", seconds);
    out += name + "\t" + buf + "\n";
  }
  return out;
}

std::map<std::string, double> decode_phases(const std::string& text) {
  std::map<std::string, double> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto tab = line.find('\t');
    double v = 0.0;
    const char* first = tab == std::string::npos ? nullptr : line.data() + tab + 1;
    const char* last = line.data() + line.size();
    if (first == nullptr || std::from_chars(first, last, v).ptr != last) {
      throw std::invalid_argument("coupler.state: phases: line '" + line +
                                  "' is not NAME<TAB>SECONDS");
    }
    out[line.substr(0, tab)] = v;
  }
  return out;
}

void write_timings_csv(const Timings& t, const Timings& at_start, std::ostream& os) {
  os << "part,wall_s,segment_s\n";
  auto row = [&](const std::string& name, double whole, double before) {
    os << name << ',' << whole << ',' << whole - before << '\n';
  };
  const auto& s = at_start;
  row("dem", t.dem, s.dem);
  row("cfd", t.cfd, s.cfd);
  row("drying", t.drying, s.drying);
  row("exchange", t.exchange, s.exchange);
  row("output", t.output, s.output);
  row("checkpoint", t.checkpoint, s.checkpoint);
  row("total", t.total, s.total);
  row("mapping", t.mapping, s.mapping);
  row("drag", t.drag, s.drag);
  row("dem_busy", t.dem_busy, s.dem_busy);
  row("cfd_busy", t.cfd_busy, s.cfd_busy);
  row("drying_busy", t.drying_busy, s.drying_busy);
  row("dem_cfd_side_by_side", t.side_by_side, s.side_by_side);  // parallel scheme (else 0)
  for (const auto& [name, seconds] : t.phases) {
    const auto before = s.phases.find(name);
    row(name, seconds, before == s.phases.end() ? 0.0 : before->second);
  }
}

}  // namespace wurster::coupler
