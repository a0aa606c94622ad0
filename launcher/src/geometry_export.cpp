// `wurster geometry export CONFIG [--set KEY=VALUE]... --output DIR [--format ascii|binary]
//  [--tolerance M] [--max-edge M]`: the vessel of geometry.* as STL, one file per wall part,
// from the analytic surfaces of libs/geometry (tessellate.hpp), so another code (LIGGGHTS'
// fix mesh/surface, a viewer) sees the walls dem-node and cfd-node use.
#include "geometry_export.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "commands.hpp"
#include "wurster/cli/cli.hpp"
#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/tessellate.hpp"
#include "wurster/geometry/vessel_config.hpp"
#include "wurster/launcher/launcher.hpp"

namespace wurster::launcher {

namespace fs = std::filesystem;

namespace {

// The command line of `wurster geometry export` (add_geometry_command).
struct ExportOptions {
  std::string config, output, format = "ascii", tolerance, max_edge;
  std::vector<std::string> overrides;
};

double length_option(const std::string& name, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size()) {
    throw std::invalid_argument("geometry export: " + name + " " + v + ": expected a length in m");
  }
  return x;
}

}  // namespace

// The export after parsing.
int export_geometry(const ExportOptions& o) {
  const std::string& config_path = o.config;
  const std::string& output = o.output;
  const std::string& format = o.format;
  const std::vector<std::string>& overrides = o.overrides;
  if (format != "ascii" && format != "binary") {
    throw std::invalid_argument("geometry export: --format " + format +
                                ": expected ascii or binary");
  }
  geometry::TessellationOptions opt;
  if (!o.tolerance.empty()) opt.chordal_tolerance = length_option("--tolerance", o.tolerance);
  if (!o.max_edge.empty()) opt.max_edge = length_option("--max-edge", o.max_edge);
  if (config_path.empty()) throw std::invalid_argument("geometry export needs a CONFIG file");
  if (output.empty()) throw std::invalid_argument("geometry export needs --output DIR");
  // Checked before any file is written (the vessel case reads them in tessellate_vessel).
  try {
    (void)geometry::angular_sectors(1.0, opt);
  } catch (const geometry::GeometryError& e) {
    throw std::invalid_argument(std::string("geometry export: --tolerance/--max-edge: ") +
                                e.what());
  }

  const config::Config cfg = load_with_overrides(config_path, overrides, nullptr, false);
  const std::string vessel = cfg.get_string("geometry.vessel");
  std::vector<geometry::MeshPart> parts;
  if (const auto p = geometry::vessel_params(cfg)) {
    parts = geometry::tessellate_vessel(*p, opt);
  } else if (vessel == "stl") {
    const double scale = cfg.get_double("geometry.stl.scale");
    parts.push_back({"stl_wall", geometry::read_stl(cfg.get_string("geometry.stl.file"), scale)});
  } else {
    throw std::invalid_argument("geometry export: geometry.vessel = " + vessel +
                                ": no walls to export (set geometry.vessel to strea1, lab_cc "
                                "or stl)");
  }
  fs::create_directories(output);
  for (const auto& part : parts) {
    const fs::path file = fs::path(output) / (part.name + ".stl");
    if (format == "ascii") {
      geometry::write_stl_ascii(file.string(), part.triangles, part.name);
    } else {
      geometry::write_stl_binary(file.string(), part.triangles);
    }
    std::cout << file.string() << ": " << part.triangles.size() << " triangles\n";
  }
  std::cout << "geometry.vessel = " << vessel << ": " << parts.size() << " files in " << output
            << " (m, " << format << ", chordal tolerance " << opt.chordal_tolerance
            << " m, max edge " << opt.max_edge << " m)\n";
  return 0;
}

Command add_geometry_command(CLI::App& wurster) {
  auto* geometry =
      wurster.add_subcommand("geometry", "The configured vessel as files other codes read");
  geometry->require_subcommand(1);
  auto* sub = geometry->add_subcommand(
      "export",
      "Write the vessel of geometry.* as STL, one file per wall part, in m: for strea1 and "
      "lab_cc each segment of the outer wall (STREA-1: base, bowl, connection, cone, "
      "chamber, top; LAB CC: plate, [connection,] cone, chamber, top) and wurster_tube "
      "(closed solid); for stl the mesh itself (stl_wall). Normals point into the "
      "gas/pellet side");
  auto o = std::make_shared<ExportOptions>();
  sub->add_option("CONFIG", o->config, "The run config file")->required();
  cli::add_set(*sub, o->overrides);
  sub->add_option("--output", o->output, "Folder of the STL files (created)")
      ->type_name("DIR")
      ->required();
  sub->add_option("--format", o->format, "ascii (what LIGGGHTS' fix mesh/surface reads) or binary")
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance,
                  "Largest distance of the mesh from the analytic surface, m (default 1e-5)")
      ->type_name("M");
  sub->add_option("--max-edge", o->max_edge,
                  "Largest triangle edge, m (default 0: one row of triangles per segment)")
      ->type_name("M");
  return {sub, [o] { return export_geometry(*o); }};
}

}  // namespace wurster::launcher
