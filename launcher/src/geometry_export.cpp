// `wurster geometry export CONFIG [--set KEY=VALUE]... --output DIR [--format ascii|binary]
//  [--tolerance M] [--max-edge M]`: the vessel of geometry.* as STL, one file per wall part,
// from the analytic surfaces of libs/geometry (tessellate.hpp), so another code (LIGGGHTS'
// fix mesh/surface, a viewer) sees the walls dem-node and cfd-node use.
#include "geometry_export.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "wurster/geometry/mesh.hpp"
#include "wurster/geometry/tessellate.hpp"
#include "wurster/geometry/vessel_config.hpp"

namespace wurster::launcher {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage =
    "usage: wurster geometry export CONFIG [--set KEY=VALUE]... --output DIR\n"
    "                               [--format ascii|binary] [--tolerance M] [--max-edge M]\n"
    "\n"
    "Writes the vessel of geometry.* as STL, one file per wall part, in m: for strea1 and\n"
    "lab_cc each segment of the outer wall (STREA-1: base, bowl, connection, cone, chamber,\n"
    "top; LAB CC: plate, [connection,] cone, chamber, top) and wurster_tube (closed solid);\n"
    "for stl the mesh itself (stl_wall). Normals point into the gas/pellet side.\n"
    "  --format     ascii (default; what LIGGGHTS' fix mesh/surface reads) or binary\n"
    "  --tolerance  largest distance of the mesh from the analytic surface, m (default 1e-5)\n"
    "  --max-edge   largest triangle edge, m (default 0: one row of triangles per segment)\n";

double length_option(const std::string& name, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size()) {
    throw std::invalid_argument("geometry export: " + name + " " + v + ": expected a length in m");
  }
  return x;
}

}  // namespace

int geometry_command(const std::vector<std::string>& args,
                     const std::function<config::Config(const std::string&,
                                                        const std::vector<std::string>&)>& load) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? std::cerr : std::cout) << kUsage;
    return args.empty() ? 2 : 0;
  }
  if (args[0] != "export") {
    throw std::invalid_argument("geometry: unknown subcommand '" + args[0] + "'; valid: export");
  }
  std::string config_path, output, format = "ascii";
  std::vector<std::string> overrides;
  geometry::TessellationOptions opt;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size())
        throw std::invalid_argument("geometry export: " + a + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--output") {
      output = value();
    } else if (a == "--set") {
      overrides.push_back(value());
    } else if (a == "--format") {
      format = value();
      if (format != "ascii" && format != "binary") {
        throw std::invalid_argument("geometry export: --format " + format +
                                    ": expected ascii or binary");
      }
    } else if (a == "--tolerance") {
      opt.chordal_tolerance = length_option(a, value());
    } else if (a == "--max-edge") {
      opt.max_edge = length_option(a, value());
    } else if (!a.empty() && a[0] == '-') {
      throw std::invalid_argument("geometry export: unknown option '" + a + "'\n" + kUsage);
    } else if (config_path.empty()) {
      config_path = a;
    } else {
      throw std::invalid_argument("geometry export: unexpected argument '" + a + "'");
    }
  }
  if (config_path.empty()) throw std::invalid_argument("geometry export needs a CONFIG file");
  if (output.empty()) throw std::invalid_argument("geometry export needs --output DIR");
  // Checked before any file is written (the vessel case reads them in tessellate_vessel).
  try {
    (void)geometry::angular_sectors(1.0, opt);
  } catch (const geometry::GeometryError& e) {
    throw std::invalid_argument(std::string("geometry export: --tolerance/--max-edge: ") +
                                e.what());
  }

  const config::Config cfg = load(config_path, overrides);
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

}  // namespace wurster::launcher
