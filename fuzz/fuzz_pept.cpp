// Fuzz target: PEPT text through the analysis readers, as `wurster-analyze` reads it: tracer
// locations (read_pept_locations, then resample onto the default 2 ms grid within gaps of at
// most detection.max_gap) and list-mode lines of response (read_lors), default parameters.
// A bad input must end in analysis::InputError (ParseError is one).

#include <cstdint>

#include "input_file.hpp"
#include "wurster/analysis/errors.hpp"
#include "wurster/analysis/params.hpp"
#include "wurster/analysis/pept_reader.hpp"

namespace wa = wurster::analysis;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wurster::fuzz::InputFile file;
  static const wa::AnalysisParams params;
  const std::string& path = file.write(data, size);
  try {
    const wa::Track track = wa::read_pept_locations(path, params.pept);
    (void)wa::resample(track, params.pept.resample, params.detection.max_gap);
  } catch (const wa::InputError&) {
  }
  try {
    (void)wa::read_lors(path, params.locator);
  } catch (const wa::InputError&) {
  }
  return 0;
}
