// The LIGGGHTS commands a run config gives (liggghts_commands, the mapping of
// docs/dem-backends.md), one per line, for a LIGGGHTS input script run by LIGGGHTS' own
// binary: dem-node/bench/run-coater-liggghts.sh writes its benchmark input with it, so the
// benchmark and the backend use the same mapping.
//
//   liggghts_input CONFIG DATA_FILE STL_DIR [--set KEY=VALUE ...]
//
// DATA_FILE: the read_data file (the caller writes it); STL_DIR: the vessel's STL files from
// `wurster geometry export` (every *.stl there, in name order; "-" for none). The time step
// is run.coupling_dt / dem.substeps. Without the backend's fix external (no coupler).
#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "wurster/dem/liggghts_input.hpp"
#include "wurster/runconfig/run_schema.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::vector<std::string> sets;
  std::vector<std::string> pos;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--set" && i + 1 < args.size()) {
      sets.push_back(args[++i]);
    } else {
      pos.push_back(args[i]);
    }
  }
  if (pos.size() != 3) {
    std::cerr << "usage: liggghts_input CONFIG DATA_FILE STL_DIR|- [--set KEY=VALUE ...]\n";
    return 2;
  }
  try {
    sets.insert(sets.begin(), "dem.backend=liggghts");  // before the keys it enables
    const auto cfg = wurster::runconfig::load_run_config(pos[0], sets);
    wurster::dem::LiggghtsFiles files;
    files.data = pos[1];
    files.external_forces = false;  // no caller to set fix external's callback
    std::ifstream data(pos[1]);     // "N atoms" in the header
    for (std::string line; std::getline(data, line);) {
      if (line.find(" atoms") != std::string::npos) {
        files.particles = std::stoul(line);
        break;
      }
    }
    if (pos[2] != "-") {
      files.stl_dir = pos[2];
      for (const auto& e : std::filesystem::directory_iterator(pos[2])) {
        if (e.path().extension() == ".stl") {
          files.stl_parts.push_back(e.path().stem().string());
        }
      }
      std::sort(files.stl_parts.begin(), files.stl_parts.end());
    }
    const double dt =
        cfg.get_double("run.coupling_dt") / static_cast<double>(cfg.get_int("dem.substeps"));
    for (const auto& c : wurster::dem::liggghts_commands(cfg, files, dt)) {
      std::cout << c << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "liggghts_input: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
