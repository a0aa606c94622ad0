// cfd-node: the gas solver process; backend chosen by cfd.backend. See `cfd-node --help`.
// `cfd-node --standalone CONFIG --output DIR` runs the backend alone (no particles: eps = 1,
// no drag) to run.end_time and writes the gas fields to DIR/gas.h5 + gas.xmf.
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <span>
#include <sstream>
#include <string>

#include "wurster/cfd/backend.hpp"
#include "wurster/io/grid_writer.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace {

std::unique_ptr<wurster::cfd::Backend> make_backend(const wurster::config::Config& cfg) {
  wurster::cfd::BackendRegistry registry;
  wurster::cfd::register_builtin_backends(registry);
  try {
    return registry.create(cfg.get_string("cfd.backend"));
  } catch (const std::invalid_argument& e) {
    throw wurster::config::ConfigError(std::string("cfd.backend: ") + e.what());
  }
}

// The summary's lines of a computed distributor split (its first line carries the gas time)
// and the tube flow.
void report_split(std::ostream& os, const std::string& sum) {
  if (sum.find("fv: distributor split computed") == std::string::npos) return;
  std::istringstream in(sum);
  for (std::string line; std::getline(in, line);) {
    if (line.find("fv: distributor split") == 0 || line.find("fv:   ") == 0 ||
        line.find("fv: at z") == 0) {
      os << line << "\n";
    }
  }
}

// The summary's pressure-drop line with the time it holds at, "cfd-node: t = T s: fv:
// pressure drop ... P Pa" (bench/run-schemes.sh averages it over its window).
void report_pressure_drop(std::ostream& os, const std::string& sum, double t) {
  std::istringstream in(sum);
  for (std::string line; std::getline(in, line);) {
    if (line.find("fv: pressure drop") == 0) {
      os << "cfd-node: t = " << t << " s: " << line << "\n";
    }
  }
}

class CfdNode final : public wurster::node::NodeLogic {
 public:
  [[nodiscard]] wurster::v1::Role role() const override { return wurster::v1::ROLE_CFD; }
  [[nodiscard]] std::vector<std::string> capabilities() const override {
    return {"backend:prescribed", "backend:fv", "grid:uniform-cartesian"};
  }
  wurster::v1::Ready init(const wurster::config::Config& cfg) override {
    backend_ = make_backend(cfg);
    report_interval_ = cfg.get_double("run.output_interval");
    wurster::v1::Ready ready;
    *ready.mutable_gas() = backend_->init(cfg);
    grid_ = ready.gas().grid();
    return ready;
  }
  wurster::v1::Envelope handle(const wurster::v1::Envelope& request) override {
    if (!request.has_cfd_advance()) {
      throw wurster::node::NodeError(
          "envelope.payload",
          "cfd-node serves cfd_advance only, got " + wurster::messages::payload_name(request));
    }
    const auto& g = request.cfd_advance().grid();
    for (int d = 0; d < 3; ++d) {
      if (g.cells(d) != grid_.cells(d) || g.lower(d) != grid_.lower(d) ||
          g.upper(d) != grid_.upper(d)) {
        throw wurster::node::NodeError("cfd_advance.grid",
                                       "grid differs from the one cfd-node reported");
      }
    }
    wurster::v1::Envelope reply;
    const auto phases_before = backend_->phase_seconds();
    try {
      *reply.mutable_gas_fields() = backend_->advance(request.cfd_advance());
    } catch (const std::invalid_argument& e) {
      throw wurster::node::NodeError("cfd_advance", e.what());
    }
    wurster::node::add_phase_seconds(reply, phases_before, backend_->phase_seconds());
    // A computed distributor split is logged every output interval (the node's log).
    since_report_ += request.cfd_advance().dt();
    if (since_report_ >= report_interval_ - 1e-9 * request.cfd_advance().dt()) {
      since_report_ = 0.0;
      const std::string sum = backend_->summary();
      report_split(std::cerr, sum);
      report_pressure_drop(std::cerr, sum, request.time() + request.cfd_advance().dt());
    }
    return reply;
  }
  std::vector<std::string> checkpoint(const std::string& dir) override {
    backend_->save_state((std::filesystem::path(dir) / "cfd.state").string());
    return {"cfd.state"};
  }
  wurster::v1::Ready restore(const std::string& dir) override {
    wurster::v1::Ready ready;
    try {
      *ready.mutable_gas() =
          backend_->load_state((std::filesystem::path(dir) / "cfd.state").string());
    } catch (const std::logic_error& e) {
      throw wurster::node::NodeError("welcome.restart_directory", e.what());
    }
    return ready;
  }

 private:
  std::unique_ptr<wurster::cfd::Backend> backend_;
  wurster::v1::GridDescriptor grid_;
  double report_interval_ = 0.0, since_report_ = 0.0;
};

void write_frame(wurster::io::GridWriter& w, const wurster::v1::GasFields& f, double t,
                 std::uint64_t step) {
  w.write(
      t, step,
      {std::span<const double>(f.velocity().data(), static_cast<std::size_t>(f.velocity_size())),
       std::span<const double>(f.pressure_gradient().data(),
                               static_cast<std::size_t>(f.pressure_gradient_size())),
       std::span<const double>(f.temperature().data(),
                               static_cast<std::size_t>(f.temperature_size())),
       std::span<const double>(f.vapour_fraction().data(),
                               static_cast<std::size_t>(f.vapour_fraction_size()))});
}

int run_standalone(const std::string& config_path, const std::string& out_dir) {
  try {
    const auto cfg = wurster::runconfig::load_run_config(config_path);
    auto backend = make_backend(cfg);
    auto fields = backend->init(cfg);
    const auto& grid = fields.grid();
    std::array<std::size_t, 3> cells{};
    std::array<double, 3> lower{};
    std::array<double, 3> spacing{};
    std::size_t ncell = 1;
    for (int d = 0; d < 3; ++d) {
      cells[d] = grid.cells(d);
      lower[d] = grid.lower(d);
      spacing[d] = (grid.upper(d) - grid.lower(d)) / static_cast<double>(grid.cells(d));
      ncell *= cells[d];
    }
    std::filesystem::create_directories(out_dir);
    wurster::io::GridWriter writer(
        out_dir, "gas", cells, lower, spacing,
        {{"velocity", "m/s", "interstitial gas velocity", 3},
         {"pressure_gradient", "Pa/m", "gas pressure gradient (hydrostatic included)", 3},
         {"temperature", "K", "gas temperature", 1},
         {"vapour_fraction", "", "vapour mass fraction", 1}},
        [&] {  // the solid cells the backend reported, as the gas output's /blocked mask
          std::vector<std::uint8_t> b(fields.solid_cell_size() > 0 ? ncell : 0, 0);
          for (const std::uint32_t c : fields.solid_cell()) b[c] = 1;
          return b;
        }());
    const double end = cfg.get_double("run.end_time");
    const double dt = cfg.get_double("run.coupling_dt");
    const double out_dt = cfg.get_double("run.output_interval");
    write_frame(writer, fields, 0.0, 0);
    wurster::v1::CfdAdvance req;
    req.set_dt(dt);
    *req.mutable_grid() = grid;
    req.mutable_gas_fraction()->Resize(static_cast<int>(ncell), 1.0);
    req.mutable_drag_implicit()->Resize(static_cast<int>(ncell), 0.0);
    req.mutable_drag_explicit()->Resize(static_cast<int>(3 * ncell), 0.0);
    const auto steps = static_cast<std::uint64_t>(std::llround(end / dt));
    double next_out = out_dt;
    for (std::uint64_t s = 1; s <= steps; ++s) {
      fields = backend->advance(req);
      const double t = static_cast<double>(s) * dt;
      if (t >= next_out - 1e-9 * dt || s == steps) {
        write_frame(writer, fields, t, s);
        next_out += out_dt;
        std::cerr << "cfd-node: t = " << t << " s\n";
        // The summary's flow-split and pressure lines at every output time, so the approach
        // to a steady state can be read from the log.
        std::istringstream sum(backend->summary());
        for (std::string line; std::getline(sum, line);) {
          if (line.find("fv: at z") == 0 || line.find("pressure drop") != std::string::npos ||
              line.find("fv: screen") == 0 || line.find("fv: distributor split") == 0 ||
              line.find("fv:   ") == 0) {
            std::cerr << "  t = " << t << " s " << line << "\n";
          }
        }
      }
    }
    writer.close();
    std::cout << backend->summary();
    std::cout << "cfd-node: wrote " << writer.h5_path() << "\n";
    return wurster::node::kExitOk;
  } catch (const wurster::config::ConfigError& e) {
    std::cerr << "cfd-node: " << e.what() << "\n";
    return wurster::node::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "cfd-node: " << e.what() << "\n";
    return wurster::node::kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // A write to a pipe or socket whose reader is gone (a peer process died; output piped into a
  // program that quit) must fail with EPIPE, which is reported, and not kill the process
  // with SIGPIPE before it can say anything.
  std::signal(SIGPIPE, SIG_IGN);
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--standalone") == 0) {
      std::string config;
      std::string output;
      for (int j = 1; j < argc; ++j) {
        const std::string a = argv[j];
        if (a == "--standalone" && j + 1 < argc) {
          config = argv[++j];
        } else if (a == "--output" && j + 1 < argc) {
          output = argv[++j];
        } else {
          std::cerr << "cfd-node: usage: cfd-node --standalone CONFIG --output DIR\n";
          return wurster::node::kExitUsage;
        }
      }
      if (config.empty() || output.empty()) {
        std::cerr << "cfd-node: usage: cfd-node --standalone CONFIG --output DIR\n";
        return wurster::node::kExitUsage;
      }
      return run_standalone(config, output);
    }
  }
  CfdNode node;
  return wurster::node::run_node(argc, argv, node, "cfd-node");
}
