#pragma once
// Every parameter of the analysis, with its default, unit and doc, in one table.
// Values are set from a YAML file (nested maps: `geometry: {gap_mm: 10}`) and/or from
// `--set geometry.gap_mm=10` on the command line; both go through the same parser, so
// the same value means the same thing in both. Stored in SI units (m, s, rad).

#include <array>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace wurster::analysis {

/// Region geometry (docs/cases.md, Geometry; Regions and cycles), STREA-1 base case by default.
struct GeometryParams {
  double tube_diameter = 0.050;                     ///< D_t, m
  double gap = 0.015;                               ///< H_p, distributor to tube bottom edge, m
  double tube_length = 0.150;                       ///< H_t, m
  double spray_height = 0.045;                      ///< spray cone height L, m
  double spray_half_angle = 0.5235987755982988;     ///< cone half-angle theta, rad (30 deg)
  std::array<double, 3> nozzle{0.0, 0.0, 0.0};      ///< cone apex (nozzle), m
  std::array<double, 3> spray_axis{0.0, 0.0, 1.0};  ///< spray direction (normalised on use)
  double bed_surface = 0.060;             ///< downbed / horizontal-transport boundary height, m
  bool bed_surface_auto = false;          ///< derive bed_surface from the solids fraction
  double bed_solids_fraction = 0.30;      ///< solids fraction that marks the bed surface (auto)
  double vessel_bottom_diameter = 0.114;  ///< D_c, for the annulus volume (auto), m
  double vessel_top_diameter = 0.250;     ///< D_e, m
  double cone_height = 0.220;             ///< H_c, height of the conical part, m
};

/// Visit detection: hysteresis and dwell so boundary jitter creates no visits.
struct DetectionParams {
  double hysteresis = 0.002;  ///< a region is left only when the centre is this far out, m
  double min_dwell = 0.0;     ///< a new region must be held this long to count, s
  double max_gap = 0.1;       ///< a particle missing longer than this restarts, s
};

/// Statistics options.
struct StatisticsParams {
  int bootstrap_samples = 1000;          ///< bootstrap replicates for confidence intervals
  unsigned long long seed = 20150101;    ///< bootstrap random seed (fixed: reproducible)
  double confidence = 0.95;              ///< confidence level of the intervals
  int histogram_bins = 30;               ///< bins of every histogram
  std::vector<double> size_class_edges;  ///< diameter edges between classes, m (empty: auto)
};

/// The steady window of the flow and cycle estimators (docs/models/analysis.md): it starts
/// where the tube entry rate is steady (MSER-5 on the rate binned at `bin`), or at `start`.
struct SteadyParams {
  bool start_auto = true;  ///< detect the start (MSER-5); false: use `start`
  double start = 0.0;      ///< window start when not automatic, s (data time)
  double bin = 0.05;       ///< bin of the tube-entry-rate series, s
  int batches = 20;        ///< batches of the batch-means intervals (Schmeiser 1982: 10-30)
};

/// PEPT location-file reading (delimited text).
struct PeptParams {
  std::string delimiter = "auto";             ///< "auto", ",", ";", "tab" or "space"
  std::array<int, 5> columns{0, 1, 2, 3, 4};  ///< 0-based fields of t, x, y, z, error (-1: none)
  bool columns_given = false;                 ///< pept.columns set: the header's names are not used
  int label_column = -1;    ///< 0-based field of the tracer label (-1: from the header, else none)
  double time_unit = 1e-3;  ///< seconds per file time unit (ms)
  double length_unit = 1e-3;                    ///< metres per file length unit (mm)
  std::array<int, 3> axes{1, 2, 3};             ///< vessel x,y,z = sign*file axis (1=x,2=y,3=z)
  std::array<double, 3> origin{0.0, 0.0, 0.0};  ///< vessel origin in file coordinates, file units
  double max_error = 0.0;      ///< drop locations with a larger error, m (0: keep all)
  double resample = 0.002;     ///< fixed output interval, s (0: no resampling)
  double diameter = 0.001749;  ///< tracer diameter, m
};

/// LIGGGHTS dump reading.
struct LiggghtsParams {
  double timestep = 1e-5;    ///< DEM time step, s (time = step * timestep)
  double length_unit = 1.0;  ///< metres per dump length unit
};

/// Velocity field in the vertical plane through the axis (azimuthal average).
struct FieldParams {
  double bin = 0.005;    ///< bin size in r and z, m
  double r_max = 0.125;  ///< outer radius of the map, m
  double z_max = 0.380;  ///< top of the map, m
};

/// Birmingham-method locator (Parker et al. 1993).
struct LocatorParams {
  int events_per_slice = 250;  ///< lines of response per location
  double f_opt = 0.3;          ///< fraction of lines kept in the final iteration
  int iterations = 8;          ///< discard iterations from all lines down to f_opt
  double length_unit = 1e-3;   ///< metres per LOR-file length unit
  double time_unit = 1e-3;     ///< seconds per LOR-file time unit
};

/// Report options.
struct ReportParams {
  bool write_visits = false;  ///< also write visits.csv and spray_passes.csv (large)
  bool write_cycles = true;   ///< write cycles.csv (one row per cycle)
};

/// All parameters of one analysis.
struct AnalysisParams {
  GeometryParams geometry;      ///< regions
  DetectionParams detection;    ///< hysteresis and dwell
  StatisticsParams statistics;  ///< bootstrap, histograms, size classes
  SteadyParams steady;          ///< steady window, batch means
  PeptParams pept;              ///< PEPT text input
  LiggghtsParams liggghts;      ///< LIGGGHTS dump input
  FieldParams field;            ///< velocity map
  LocatorParams locator;        ///< list-mode locator
  ReportParams report;          ///< what to write
};

/// The name of a time unit given in seconds per unit (1 -> "s", 1e-3 -> "ms", 1e-6 -> "us").
std::string time_unit_name(double seconds_per_unit);
/// The name of a length unit given in metres per unit ("m", "cm", "mm", "um").
std::string length_unit_name(double metres_per_unit);

/// One parameter: dotted key, unit as the user writes it, doc, and accessors.
struct ParamSpec {
  std::string key;   ///< dotted path, e.g. "geometry.gap_mm"
  std::string unit;  ///< unit of the value as written ("mm", "s", "" ...)
  std::string doc;   ///< one-line doc
  std::function<void(AnalysisParams&, const std::string&)> set;  ///< parse and store
  std::function<std::string(const AnalysisParams&)> get;         ///< current value as text
};

/// The table of every parameter, in documentation order.
const std::vector<ParamSpec>& param_specs();

/// Sets one parameter from "key=value"; throws InputError naming the key and value.
void apply_setting(AnalysisParams& params, const std::string& key_equals_value);

/// Sets parameters from a YAML file; throws InputError naming file, line and key.
void apply_yaml_file(AnalysisParams& params, const std::string& path);

/// Writes the parameter reference (key, unit, default, doc) as a Markdown table.
void write_param_reference(std::ostream& out);

/// Checks cross-parameter consistency; throws InputError naming the key.
void validate(const AnalysisParams& params);

/// Takes the vessel of a simulation run from its resolved configuration (the
/// config.resolved.yaml that `wurster run` writes): for geometry.vessel strea1 or lab_cc the
/// tube diameter d_t, gap h_p, tube length h_t, the spray cone (geometry.spray_cone.*; for
/// older run folders the drying node's drying.spray.* cone when listed, else
/// geometry.VESSEL.spray_height and spray_half_angle: docs/models/spray-cone.md) and, for
/// the automatic bed surface, d_c, d_e, h_c; the bed surface becomes `auto` (from the solids
/// fraction), since a fixed height only fits the vessel it was chosen for. Returns a one-line
/// note of what was taken, or "" when the file has no such vessel (then nothing changes).
/// Applied before --config files and --set, which override it, except the spray cone: the
/// CLI refuses parameters that change a run's cone.
std::string apply_run_geometry(AnalysisParams& params, const std::string& resolved_yaml_path);

}  // namespace wurster::analysis
