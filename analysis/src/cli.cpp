#include "wurster/analysis/cli.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <iostream>

#include "wurster/analysis/analyzer.hpp"
#include "wurster/analysis/errors.hpp"
#include "wurster/analysis/liggghts_reader.hpp"
#include "wurster/analysis/locator.hpp"
#include "wurster/analysis/params.hpp"
#include "wurster/analysis/pept_reader.hpp"
#include "wurster/analysis/report.hpp"
#include "wurster/analysis/run_reader.hpp"
#include "wurster/cli/cli.hpp"
#include "wurster/io/run_dir.hpp"

namespace wurster::analysis {
namespace {

class UsageError : public InputError {
 public:
  using InputError::InputError;
};

struct Options {
  std::string command;
  std::vector<std::string> positional;
  std::string out;
  std::string format = "auto";
  std::string label;
  AnalysisParams params;             // defaults, then --config files, then --set
  std::vector<std::string> configs;  // kept to rebuild the parameters per run directory
  std::vector<std::string> sets;
};

// The parameters for one input: for a simulation run directory its own vessel
// (config.resolved.yaml) comes first, then --config files and --set as for every input.
AnalysisParams params_for(const Options& o, const std::string& input, std::string* note) {
  namespace fs = std::filesystem;
  fs::path dir = fs::is_directory(input) ? fs::path(input) : fs::path(input).parent_path();
  const fs::path resolved = dir / "config.resolved.yaml";
  if (!fs::exists(resolved) || !fs::exists(dir / "particles.h5")) return o.params;
  AnalysisParams p;
  *note = apply_run_geometry(p, resolved.string());
  if (note->empty()) return o.params;
  const GeometryParams run = p.geometry;
  for (const auto& c : o.configs) apply_yaml_file(p, c);
  for (const auto& s : o.sets) apply_setting(p, s);
  // One spray cone: the run's (the one its drying node sprayed), not a second one here.
  const auto& g = p.geometry;
  if (g.spray_height != run.spray_height || g.spray_half_angle != run.spray_half_angle ||
      g.nozzle != run.nozzle || g.spray_axis != run.spray_axis) {
    throw InputError(input +
                     ": the run's config.resolved.yaml defines the spray cone "
                     "(geometry.spray_cone.*); the parameters geometry.spray_height_mm, "
                     "spray_half_angle_deg, nozzle_mm and spray_axis apply to PEPT and LIGGGHTS "
                     "inputs only");
  }
  validate(p);
  *note += p.geometry.bed_surface_auto
               ? std::string("; bed surface from the solids fraction")
               : "; bed surface " + std::to_string(1e3 * p.geometry.bed_surface) + " mm";
  return p;
}

// The subcommands and their options (CLI11 through libs/cli); the commands check the
// number of inputs themselves.
struct Parser {
  CLI::App app{
      "wurster-analyze: cycle and residence times, spray statistics, growth model, "
      "PEPT. INPUT: a Wurster run directory (or its particles.h5), a PEPT location "
      "file, or LIGGGHTS dump file(s) (a file, or a directory of them). Exit codes: 0 "
      "done, 1 failure, 2 usage, parameter or input error.",
      "wurster-analyze"};
  Options o;

  Parser() {
    cli::init(app);
    app.require_subcommand(0, 1);  // none is answered by run_cli
    auto* analyze =
        app.add_subcommand("analyze", "Analyse one input into a report (DIR/index.html)");
    analyze->add_option("INPUT", o.positional, "The input")->required();
    common(*analyze, "Report folder");
    auto* compare = app.add_subcommand(
        "compare", "Analyse two or more inputs and compare them (DIR/index.html)");
    compare->add_option("INPUT", o.positional, "[LABEL=]INPUT, two or more")->required();
    common(*compare, "Report folder");
    auto* locate = app.add_subcommand(
        "locate", "Locate a PEPT tracer from lines of response (LOR_FILE) into LOCATIONS.csv");
    locate->add_option("LOR_FILE", o.positional, "The lines of response")->required();
    common(*locate, "Locations file (CSV)");
    app.add_subcommand("params", "Print the parameter reference (Markdown)");
  }

  void common(CLI::App& sub, const std::string& out_doc) {
    sub.add_option("--out", o.out, out_doc)->type_name("DIR")->required();
    sub.add_option("--format", o.format, "Input format")
        ->check(CLI::IsMember({"auto", "run", "pept", "liggghts"}))
        ->capture_default_str();
    sub.add_option("--label", o.label, "Name of the input in the report")->type_name("NAME");
    sub.add_option("--config", o.configs, "Parameter file (YAML; repeatable, in order)")
        ->type_name("FILE.yaml")
        ->expected(1)
        ->take_all()
        ->allow_extra_args(false);
    cli::add_set(sub, o.sets)
        ->description(
            "Override one parameter after the --config files, e.g. --set "
            "geometry.bed_surface_mm=30 (repeatable; `wurster-analyze params` lists "
            "them)");
  }
};

// The parameters: defaults, then the --config files, then --set, so the command line wins.
void apply_parameters(Options& o) {
  for (const auto& c : o.configs) {
    apply_yaml_file(o.params, c);
  }
  for (const auto& s : o.sets) {
    apply_setting(o.params, s);
  }
  validate(o.params);
}

struct Analysed {
  AnalysisResult result;
  Report report;
  AnalysisParams params;  // what was used (a run directory's vessel, then --config, --set)
};

Analysed analyse(const std::string& input, const std::string& format_in, const std::string& label,
                 const AnalysisParams& params, std::ostream& out,
                 const std::vector<std::string>& notes_in = {}) {
  namespace fs = std::filesystem;
  std::string format = format_in;
  if (!fs::exists(input)) {
    throw InputError(input + ": no such file or directory");
  }
  if (format == "auto") {
    if (fs::is_directory(input)) {
      format = fs::exists(fs::path(input) / "particles.h5") ? "run" : "liggghts";
    } else if (input.ends_with(".h5")) {
      format = "run";
    } else {
      format = is_liggghts_dump(input) ? "liggghts" : "pept";
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  Analysed a;
  std::vector<std::string> notes = notes_in;
  double bed = params.geometry.bed_surface;
  if (format == "run") {
    // A run whose launcher was killed left its .h5 marked open for write; with no process
    // of it left (io/run_dir.hpp), clear the marks so any reader opens them after this.
    const fs::path dir = fs::is_directory(input) ? fs::path(input) : fs::path(input).parent_path();
    if (io::is_run_dir(dir) && !io::run_in_use(dir)) {
      try {
        for (const auto& f : io::repair_run_dir(dir)) {
          notes.push_back("cleared the write mark a killed run left on " + f);
        }
      } catch (const std::exception& e) {
        notes.push_back(std::string("could not clear the write marks (read with SWMR): ") +
                        e.what());
      }
    }
    if (params.geometry.bed_surface_auto) {
      // Pre-pass over about 50 frames spread over the run.
      BedSurfaceEstimator est(params.geometry);
      const RunInfo probe = read_run(
          input, [](const FrameView&) {}, std::uint64_t{1} << 62);
      read_run(
          input, [&](const FrameView& f) { est.add_frame(f); },
          std::max<std::uint64_t>(1, probe.frames / 50));
      bed = est.estimate();
      notes.push_back("bed surface derived from the solids fraction: " + std::to_string(1e3 * bed) +
                      " mm");
    }
    Analyzer analyzer(params, bed);
    const RunInfo info = read_run(input, [&](const FrameView& f) { analyzer.add_frame(f); });
    if (info.frames == 0) {
      throw InputError(info.path + ": no complete frames");
    }
    a.result = analyzer.finish();
  } else if (format == "liggghts") {
    if (params.geometry.bed_surface_auto) {
      BedSurfaceEstimator est(params.geometry);
      read_liggghts(input, params.liggghts, [&](const FrameView& f) { est.add_frame(f); });
      bed = est.estimate();
      notes.push_back("bed surface derived from the solids fraction: " + std::to_string(1e3 * bed) +
                      " mm");
    }
    Analyzer analyzer(params, bed);
    if (read_liggghts(input, params.liggghts, [&](const FrameView& f) { analyzer.add_frame(f); }) ==
        0) {
      throw InputError(input + ": no snapshots");
    }
    a.result = analyzer.finish();
  } else {
    if (params.geometry.bed_surface_auto) {
      throw InputError(
          "geometry.bed_surface_mm = auto needs a simulation run (solids fraction); give a "
          "height for PEPT data");
    }
    std::vector<Track> tracks = read_pept_tracks(input, params.pept);
    std::size_t dropped = 0;
    for (const auto& tr : tracks) dropped += tr.dropped_error;
    notes.push_back(std::to_string(tracks.front().lines_read) + " location lines read, " +
                    std::to_string(dropped) + " dropped by pept.max_error_mm, " +
                    std::to_string(tracks.size()) + " tracer(s)");
    for (const auto& w : check_pept_input(tracks, params.pept, params.geometry, input)) {
      std::cerr << "wurster-analyze: warning: " << input << ": " << w << "\n";
      notes.push_back("warning: " + w);
    }
    if (params.pept.resample > 0.0) {
      for (auto& tr : tracks) tr = resample(tr, params.pept.resample, params.detection.max_gap);
    }
    Analyzer analyzer(params, bed);
    feed_tracks(tracks, params.pept.diameter, params.detection.max_gap, analyzer);
    a.result = analyzer.finish();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string name = label.empty() ? fs::path(input).filename().string() : label;
  a.report = build_report(a.result, params, name, input, format);
  a.report.notes = notes;
  out << name << ": " << a.result.frames << " frames, " << a.result.samples << " samples, "
      << a.result.particles.size() << " particle(s), " << a.result.cycles.size() << " cycles ("
      << a.report.classes.front().ideal_cycles << " ideal), read and analysed in " << seconds
      << " s\n";
  return a;
}

// One input with its own parameters (params_for), the vessel note printed and kept in the
// report.
Analysed analyse_input(const Options& o, const std::string& input, const std::string& label,
                       std::ostream& out) {
  std::string note;
  AnalysisParams params = params_for(o, input, &note);
  if (!note.empty()) out << note << "\n";
  Analysed a = analyse(input, o.format, label, params, out,
                       note.empty() ? std::vector<std::string>{} : std::vector<std::string>{note});
  a.params = std::move(params);
  return a;
}

int command_analyze(const Options& o, std::ostream& out) {
  if (o.positional.size() != 1) {
    throw UsageError("analyze: needs exactly one INPUT");
  }
  if (o.out.empty()) {
    throw UsageError("analyze: --out DIR is required");
  }
  Analysed a = analyse_input(o, o.positional[0], o.label, out);
  const auto files = write_report(a.report, a.result, a.params, o.out);
  const auto& ct = a.report.classes.front().find("cycle_time", "all")->summary;
  out << "cycle time: mean " << ct.mean << " s, std " << ct.std << " s, RSD " << ct.rsd
      << " (n = " << ct.n << ")\n";
  out << "report: " << (std::filesystem::path(o.out) / "index.html").string() << " ("
      << files.size() << " files)\n";
  return 0;
}

int command_compare(const Options& o, std::ostream& out) {
  if (o.positional.size() < 2) {
    throw UsageError("compare: needs at least two inputs");
  }
  if (o.out.empty()) {
    throw UsageError("compare: --out DIR is required");
  }
  std::vector<Report> reports;
  for (const auto& p : o.positional) {
    std::string label;
    std::string input = p;
    const auto eq = p.find('=');
    if (eq != std::string::npos && !std::filesystem::exists(p)) {
      label = p.substr(0, eq);
      input = p.substr(eq + 1);
    }
    Analysed a = analyse_input(o, input, label, out);
    std::string sub = a.report.label;
    for (char& c : sub) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
        c = '_';
      }
    }
    write_report(a.report, a.result, a.params, (std::filesystem::path(o.out) / sub).string());
    reports.push_back(std::move(a.report));
  }
  write_comparison(reports, o.out);
  out << "comparison: " << (std::filesystem::path(o.out) / "index.html").string() << "\n";
  return 0;
}

int command_locate(const Options& o, std::ostream& out) {
  if (o.positional.size() != 1) {
    throw UsageError("locate: needs exactly one LOR_FILE");
  }
  if (o.out.empty()) {
    throw UsageError("locate: --out FILE is required");
  }
  const auto lors = read_lors(o.positional[0], o.params.locator);
  const auto locations = locate(lors, o.params.locator);
  write_locations(o.out, locations);
  out << lors.size() << " lines of response -> " << locations.size() << " locations in " << o.out
      << "\n";
  return 0;
}

}  // namespace

int run_cli(const std::vector<std::string>& args_in, std::ostream& out, std::ostream& err) {
  std::vector<std::string> args = args_in;
  if (!args.empty() && args[0] == "help") {
    args[0] = "--help";  // (the old spelling)
  }
  Parser parser;
  if (const auto rc = cli::parse(parser.app, args, out, err)) {
    return *rc;
  }
  Options& o = parser.o;
  if (parser.app.get_subcommands().empty()) {
    err << "wurster-analyze: a command is required (analyze, compare, locate, params)\nsee "
           "'wurster-analyze --help' for the commands\n";
    return 2;
  }
  o.command = parser.app.get_subcommands().front()->get_name();
  try {
    apply_parameters(o);
    if (o.command == "analyze") {
      return command_analyze(o, out);
    }
    if (o.command == "compare") {
      return command_compare(o, out);
    }
    if (o.command == "locate") {
      return command_locate(o, out);
    }
    write_param_reference(out);  // params
    return 0;
  } catch (const UsageError& e) {
    err << "wurster-analyze: " << e.what() << "\nsee 'wurster-analyze " << o.command
        << " --help' for the options\n";
    return 2;
  } catch (const InputError& e) {
    err << "wurster-analyze: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "wurster-analyze: failed: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace wurster::analysis
