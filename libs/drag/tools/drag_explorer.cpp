// wurster-drag: tabulates the registered drag laws over a gas-fraction range and draws them.
//
//   wurster-drag --models gidaspow,beetstra|all --slip 1,5 --eps-min 0.4 --eps-max 1.0
//                --points 61 --diameter 1.75e-3 --density 1.2041 --viscosity 1.813e-5
//                [--param gidaspow.blend=1 ...] --out DIR
//   wurster-drag --list          (the registered laws and their parameters)
//
// Writes DIR/drag_table.csv and DIR/drag_comparison.svg (hand-written SVG, one panel per slip
// velocity, beta on a log axis). CSV columns: model, slip_m_per_s, gas_fraction,
// beta [kg m^-3 s^-1], k_p [kg/s], F = K_p / (3 pi mu d eps) [-] (the BVK/Tang normalisation
// of docs/models/drag.md, conventions). Bad options: message on stderr, exit status 2; failure to
// write, 1.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/cli/cli.hpp"
#include "wurster/drag/drag_law.hpp"
#include "wurster/drag/kernels.hpp"

namespace wd = wurster::drag;

namespace {

/// A command-line mistake: reported with the usage, exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  std::vector<std::string> models;
  std::vector<double> slips = {1.0, 5.0};
  double eps_min = 0.4;
  double eps_max = 1.0;
  int points = 61;
  double diameter = 1.75e-3;
  double density = 1.2041;
  double viscosity = 1.813e-5;
  std::map<std::string, wd::Params> params;  // per model
  std::filesystem::path out = ".";
};

double parse_number(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value)) {
    throw UsageError(option + ": '" + text + "' is not a number");
  }
  return value;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream stream(text);
  while (std::getline(stream, part, sep)) {
    parts.push_back(part);
  }
  if (!text.empty() && text.back() == sep) {
    parts.emplace_back();
  }
  return parts;
}

// The command line as given (CLI11 through libs/cli); build_options checks the values.
struct RawOptions {
  std::string models = "all";
  std::string slip, eps_min, eps_max, points, diameter, density, viscosity;
  std::vector<std::string> params;
  std::string out = ".";
  bool list = false;
};

void declare(CLI::App& app, RawOptions& r) {
  app.add_option("--models", r.models, "Drag laws to tabulate, or all (--list names them)")
      ->type_name("NAME,NAME,...")
      ->capture_default_str();
  app.add_option("--slip", r.slip, "Slip speeds |u - v| in m/s (default 1,5); one plot panel each")
      ->type_name("W,W,...");
  app.add_option("--eps-min", r.eps_min, "Smallest gas fraction, > 0 (default 0.4)")
      ->type_name("E");
  app.add_option("--eps-max", r.eps_max, "Largest gas fraction, <= 1 (default 1.0)")
      ->type_name("E");
  app.add_option("--points", r.points, "Gas-fraction points, >= 2 (default 61)")->type_name("N");
  app.add_option("--diameter", r.diameter, "Particle diameter in m (default 1.75e-3)")
      ->type_name("D");
  app.add_option("--density", r.density, "Gas density in kg/m3 (default 1.2041, air 20 C)")
      ->type_name("RHO");
  app.add_option("--viscosity", r.viscosity, "Gas viscosity in Pa s (default 1.813e-5, air 20 C)")
      ->type_name("MU");
  app.add_option("--param", r.params, "Model parameter, e.g. gidaspow.blend=1 (repeatable)")
      ->type_name("MODEL.NAME=VALUE")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("--out", r.out, "Output folder, created if missing")
      ->type_name("DIR")
      ->capture_default_str();
  app.add_flag("--list", r.list,
               "List the registered drag laws (name, source, Reynolds number, parameters with "
               "unit, default and range; the names coupling.drag.model takes) and exit");
}

// --list: every registered law, as coupling.drag.model and coupling.drag.<model>.* take them.
void print_list(const wd::DragRegistry& registry, std::ostream& os) {
  for (const auto& e : registry.entries()) {
    os << e.name << ": " << e.doc << "\n  Reynolds number: " << e.reynolds << "\n";
    for (const auto& p : e.params) {
      os << "  " << e.name << "." << p.name << " = " << p.default_value
         << (p.unit.empty() ? "" : " " + p.unit) << " in [" << p.min << ", " << p.max
         << "]: " << p.doc << "\n";
    }
  }
}

Options build_options(const RawOptions& r, const wd::DragRegistry& registry) {
  Options o;
  const std::string& models_text = r.models;
  if (!r.slip.empty()) {
    o.slips.clear();
    for (const auto& s : split(r.slip, ',')) {
      const double w = parse_number("--slip", s);
      if (w < 0.0) {
        throw UsageError("--slip: " + s + " is negative; slip speeds are >= 0 m/s");
      }
      o.slips.push_back(w);
    }
    if (o.slips.empty()) {
      throw UsageError("--slip needs at least one value");
    }
  }
  if (!r.eps_min.empty()) o.eps_min = parse_number("--eps-min", r.eps_min);
  if (!r.eps_max.empty()) o.eps_max = parse_number("--eps-max", r.eps_max);
  if (!r.points.empty()) {
    const double n = parse_number("--points", r.points);
    if (n != std::floor(n) || n < 2 || n > 100000) {
      throw UsageError("--points: '" + r.points + "' must be an integer in [2, 100000]");
    }
    o.points = static_cast<int>(n);
  }
  if (!r.diameter.empty()) o.diameter = parse_number("--diameter", r.diameter);
  if (!r.density.empty()) o.density = parse_number("--density", r.density);
  if (!r.viscosity.empty()) o.viscosity = parse_number("--viscosity", r.viscosity);
  for (const auto& value : r.params) {
    const auto dot = value.find('.');
    const auto eq = value.find('=');
    if (dot == std::string::npos || eq == std::string::npos || eq < dot) {
      throw UsageError("--param: '" + value + "' is not MODEL.NAME=VALUE");
    }
    o.params[value.substr(0, dot)][value.substr(dot + 1, eq - dot - 1)] =
        parse_number("--param", value.substr(eq + 1));
  }
  if (r.out.empty()) {
    throw UsageError("--out needs a folder");
  }
  o.out = r.out;
  if (models_text == "all") {
    for (const auto& e : registry.entries()) {
      o.models.push_back(e.name);
    }
  } else {
    for (const auto& m : split(models_text, ',')) {
      if (registry.find(m) == nullptr) {
        throw UsageError("--models: unknown drag law '" + m + "'; valid: " + registry.names() +
                         ", or all");
      }
      if (std::find(o.models.begin(), o.models.end(), m) == o.models.end()) {
        o.models.push_back(m);
      }
    }
  }
  if (o.models.empty()) {
    throw UsageError("--models: no model given");
  }
  for (const auto& [model, p] : o.params) {
    if (std::find(o.models.begin(), o.models.end(), model) == o.models.end()) {
      throw UsageError("--param: model '" + model + "' is not among --models");
    }
    try {
      (void)registry.create(model, p);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--param: ") + e.what());
    }
  }
  if (!(o.eps_min > 0.0 && o.eps_max <= 1.0 && o.eps_min < o.eps_max)) {
    throw UsageError("gas-fraction range: need 0 < --eps-min < --eps-max <= 1");
  }
  if (!(o.diameter > 0.0)) {
    throw UsageError("--diameter must be > 0 m");
  }
  if (!(o.density > 0.0)) {
    throw UsageError("--density must be > 0 kg/m3");
  }
  if (!(o.viscosity > 0.0)) {
    throw UsageError("--viscosity must be > 0 Pa s");
  }
  return o;
}

struct Row {
  std::string model;
  double slip;
  double eps;
  wd::DragResult r;
  double f_norm;
};

std::string num(double x, int precision = 10) {
  std::ostringstream s;
  s.precision(precision);
  s << x;
  return s.str();
}

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Tick step of 1, 2 or 5 times a power of ten giving about `target` intervals.
double nice_step(double span, int target) {
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      return m * mag;
    }
  }
  return 10.0 * mag;
}

void write_svg(const std::filesystem::path& path, const Options& o, const std::vector<Row>& rows) {
  static const std::vector<std::string> colours = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                   "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                                   "#bcbd22", "#17becf", "#000000", "#aec7e8"};
  static const std::vector<std::string> dashes = {"", "6,3", "2,2", "8,3,2,3"};
  const double pw = 460;  // panel plot area
  const double ph = 340;
  const double ml = 80;  // panel margins
  const double mr = 20;
  const double mt = 40;
  const double mb = 60;
  const double legend_w = 190;
  const std::size_t n_panels = o.slips.size();
  const std::size_t cols = std::min<std::size_t>(n_panels, 3);
  const std::size_t panel_rows = (n_panels + cols - 1) / cols;
  const double cell_w = ml + pw + mr;
  const double cell_h = mt + ph + mb;
  const double title_h = 40;
  const double width = static_cast<double>(cols) * cell_w + legend_w;
  const double height = title_h + std::max(static_cast<double>(panel_rows) * cell_h,
                                           30.0 + 22.0 * static_cast<double>(o.models.size()));

  std::ofstream svg(path);
  if (!svg) {
    throw std::runtime_error("cannot write " + path.string());
  }
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\""
      << num(height) << "\" viewBox=\"0 0 " << num(width) << " " << num(height)
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << num(width) << "\" height=\"" << num(height)
      << "\" fill=\"white\"/>\n";
  svg << "<text x=\"" << num(width / 2) << "\" y=\"26\" text-anchor=\"middle\" font-size=\"16\">"
      << xml_escape("Interphase drag coefficient \u03b2 vs gas fraction (d = " +
                    num(o.diameter, 4) + " m, \u03c1 = " + num(o.density, 5) +
                    " kg/m\u00b3, \u03bc = " + num(o.viscosity, 4) + " Pa s)")
      << "</text>\n";

  const double xlo = o.eps_min;
  const double xhi = o.eps_max;
  for (std::size_t p = 0; p < n_panels; ++p) {
    const double slip = o.slips[p];
    const std::size_t col = p % cols;  // panels fill the grid row by row
    const std::size_t row = p / cols;
    const double ox = static_cast<double>(col) * cell_w + ml;
    const double oy = title_h + static_cast<double>(row) * cell_h + mt;
    double bmin = std::numeric_limits<double>::infinity();
    double bmax = 0.0;
    for (const auto& r : rows) {
      if (r.slip == slip && r.r.beta > 0.0 && std::isfinite(r.r.beta)) {
        bmin = std::min(bmin, r.r.beta);
        bmax = std::max(bmax, r.r.beta);
      }
    }
    svg << "<g class=\"panel\">\n";
    svg << "<text x=\"" << num(ox + pw / 2) << "\" y=\"" << num(oy - 12)
        << "\" text-anchor=\"middle\" font-size=\"14\">slip w = " << num(slip, 6)
        << " m/s</text>\n";
    svg << "<rect x=\"" << num(ox) << "\" y=\"" << num(oy) << "\" width=\"" << num(pw)
        << "\" height=\"" << num(ph) << "\" fill=\"none\" stroke=\"black\"/>\n";
    // x axis: linear gas fraction.
    const double xstep = nice_step(xhi - xlo, 6);
    auto sx = [&](double eps) { return ox + (eps - xlo) / (xhi - xlo) * pw; };
    for (double t = std::ceil(xlo / xstep - 1e-9) * xstep; t <= xhi + 1e-9 * xstep; t += xstep) {
      const double x = sx(t);
      svg << "<line x1=\"" << num(x) << "\" y1=\"" << num(oy) << "\" x2=\"" << num(x) << "\" y2=\""
          << num(oy + ph) << "\" stroke=\"#dddddd\"/>\n"
          << "<text x=\"" << num(x) << "\" y=\"" << num(oy + ph + 18)
          << "\" text-anchor=\"middle\">" << num(t, 4) << "</text>\n";
    }
    svg << "<text x=\"" << num(ox + pw / 2) << "\" y=\"" << num(oy + ph + 42)
        << "\" text-anchor=\"middle\">gas fraction \u03b5 [-]</text>\n";
    svg << "<text transform=\"translate(" << num(ox - 58) << "," << num(oy + ph / 2)
        << ") rotate(-90)\" text-anchor=\"middle\">\u03b2 [kg m\u207b\u00b3 s\u207b\u00b9]"
           " (log scale)</text>\n";
    if (!(bmax > 0.0)) {
      svg << "<text x=\"" << num(ox + pw / 2) << "\" y=\"" << num(oy + ph / 2)
          << "\" text-anchor=\"middle\">no positive \u03b2 to plot</text>\n</g>\n";
      continue;
    }
    // y axis: log10 beta over whole decades.
    const double dlo = std::floor(std::log10(bmin));
    double dhi = std::ceil(std::log10(bmax));
    if (dhi <= dlo) {
      dhi = dlo + 1.0;
    }
    auto sy = [&](double beta) { return oy + ph - (std::log10(beta) - dlo) / (dhi - dlo) * ph; };
    const int dstep = std::max(1, static_cast<int>(std::ceil((dhi - dlo) / 8.0)));
    for (int k = static_cast<int>(dlo); k <= static_cast<int>(dhi); k += dstep) {
      const double y = sy(std::pow(10.0, k));
      svg << "<line x1=\"" << num(ox) << "\" y1=\"" << num(y) << "\" x2=\"" << num(ox + pw)
          << "\" y2=\"" << num(y) << "\" stroke=\"#dddddd\"/>\n"
          << "<text x=\"" << num(ox - 6) << "\" y=\"" << num(y + 4)
          << "\" text-anchor=\"end\">10<tspan dy=\"-5\" font-size=\"9\">" << k
          << "</tspan></text>\n";
    }
    // One polyline per model; points with beta <= 0 (eps = 1) cannot be drawn on a log axis
    // and break the line.
    for (std::size_t m = 0; m < o.models.size(); ++m) {
      const std::string style =
          "fill=\"none\" stroke=\"" + colours[m % colours.size()] + "\" stroke-width=\"1.6\"" +
          (dashes[(m / colours.size()) % dashes.size()].empty()
               ? std::string()
               : " stroke-dasharray=\"" + dashes[(m / colours.size()) % dashes.size()] + "\"");
      std::vector<std::string> segment;
      auto flush = [&] {
        if (segment.size() >= 2) {
          svg << "<polyline class=\"" << o.models[m] << "\" " << style << " points=\"";
          for (const auto& pt : segment) {
            svg << pt << ' ';
          }
          svg << "\"/>\n";
        }
        segment.clear();
      };
      for (const auto& r : rows) {
        if (r.slip != slip || r.model != o.models[m]) {
          continue;
        }
        if (r.r.beta > 0.0 && std::isfinite(r.r.beta)) {
          segment.push_back(num(sx(r.eps), 7) + "," + num(sy(r.r.beta), 7));
        } else {
          flush();
        }
      }
      flush();
    }
    svg << "</g>\n";
  }
  // Legend, right of the panels.
  const double lx = static_cast<double>(cols) * cell_w + 10;
  const double ly = title_h + mt;
  svg << "<g class=\"legend\">\n<text x=\"" << num(lx) << "\" y=\"" << num(ly)
      << "\" font-weight=\"bold\">drag law</text>\n";
  for (std::size_t m = 0; m < o.models.size(); ++m) {
    const double y = ly + 22.0 * static_cast<double>(m + 1);
    const std::string& dash = dashes[(m / colours.size()) % dashes.size()];
    svg << "<line x1=\"" << num(lx) << "\" y1=\"" << num(y - 4) << "\" x2=\"" << num(lx + 30)
        << "\" y2=\"" << num(y - 4) << "\" stroke=\"" << colours[m % colours.size()]
        << "\" stroke-width=\"2\"" << (dash.empty() ? "" : " stroke-dasharray=\"" + dash + "\"")
        << "/>\n<text x=\"" << num(lx + 36) << "\" y=\"" << num(y) << "\">"
        << xml_escape(o.models[m]) << "</text>\n";
  }
  svg << "</g>\n</svg>\n";
  if (!svg) {
    throw std::runtime_error("error while writing " + path.string());
  }
}

int run(const Options& o, const wd::DragRegistry& registry) {
  std::vector<Row> rows;
  for (const auto& model : o.models) {
    const auto it = o.params.find(model);
    const auto law = registry.create(model, it == o.params.end() ? wd::Params{} : it->second);
    for (double slip : o.slips) {
      for (int i = 0; i < o.points; ++i) {
        // The last point is eps_max exactly (e.g. 1.0), not 1 - round-off.
        const double eps = i == o.points - 1
                               ? o.eps_max
                               : o.eps_min + (o.eps_max - o.eps_min) * i / (o.points - 1);
        wd::DragInput in;
        in.gas_fraction = eps;
        in.slip_speed = slip;
        in.diameter = o.diameter;
        in.gas_density = o.density;
        in.gas_viscosity = o.viscosity;
        const auto r = law->evaluate(in);
        const double f = r.k_p / (3.0 * std::numbers::pi * o.viscosity * o.diameter * eps);
        rows.push_back({model, slip, eps, r, f});
      }
    }
  }
  std::filesystem::create_directories(o.out);
  const auto csv_path = o.out / "drag_table.csv";
  std::ofstream csv(csv_path);
  if (!csv) {
    throw std::runtime_error("cannot write " + csv_path.string());
  }
  csv << "model,slip_m_per_s,gas_fraction,beta,k_p,F\n";
  for (const auto& r : rows) {
    csv << r.model << ',' << num(r.slip, 12) << ',' << num(r.eps, 12) << ',' << num(r.r.beta, 12)
        << ',' << num(r.r.k_p, 12) << ',' << num(r.f_norm, 12) << '\n';
  }
  csv.close();
  if (!csv) {
    throw std::runtime_error("error while writing " + csv_path.string());
  }
  const auto svg_path = o.out / "drag_comparison.svg";
  write_svg(svg_path, o, rows);
  std::cout << "wrote " << csv_path.string() << " (" << rows.size() << " rows) and "
            << svg_path.string() << '\n';
  return 0;
}

int drag_main(int argc, char** argv) {
  wd::DragRegistry registry;
  wd::register_builtin_drag_laws(registry);
  CLI::App app{
      "wurster-drag: tabulates the registered drag laws over a gas-fraction range and "
      "draws them: OUT/drag_table.csv and OUT/drag_comparison.svg.",
      "wurster-drag"};
  wurster::cli::init(app);
  RawOptions raw;
  declare(app, raw);
  if (const auto rc = wurster::cli::parse(app, argc, argv)) {
    return *rc;
  }
  if (raw.list) {
    print_list(registry, std::cout);
    return 0;
  }
  Options options;
  try {
    options = build_options(raw, registry);
  } catch (const UsageError& e) {
    std::cerr << "wurster-drag: " << e.what() << "\nsee 'wurster-drag --help' for the options\n";
    return 2;
  }
  return run(options, registry);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return drag_main(argc, argv);
  } catch (const std::exception& e) {  // setting up the registry or the command line, or the run
    std::cerr << "wurster-drag: " << e.what() << '\n';
    return 1;
  }
}
