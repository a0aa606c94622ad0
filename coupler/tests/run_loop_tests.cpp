// The run loop through the in-process channel with fake nodes (node::serve over
// transport::make_inproc_network, one thread per node): the order of the messages in each
// coupling scheme and which particles the gas sees, a node's error stopping the run with
// its message, a restart from a checkpoint, what drying-node's Ready tells (DryingReport),
// and the scheme registry.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "wurster/coupler/coupler.hpp"
#include "wurster/coupler/coupling_scheme.hpp"
#include "wurster/node/checkpoint.hpp"
#include "wurster/node/node_runtime.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace {

namespace fs = std::filesystem;
namespace wc = wurster::coupler;
namespace v1 = wurster::v1;
using namespace std::chrono_literals;

// 10 x 1 x 1 cells of 20 mm along x; two 2 mm pellets start in cell 0 and move one cell
// (20 mm) along x per coupling step of 1 ms (20 m/s), so each step they sit in another cell.
constexpr double kDt = 1e-3, kSpeed = 20.0;

std::string config_yaml(const std::string& scheme, double end_time, double checkpoint = 0.0,
                        bool drying = false, double gas_interval = 0.0) {
  std::ostringstream y;
  y << "run:\n  name: loop\n  end_time: " << end_time << "\n  coupling_dt: " << kDt
    << "\n  output_interval: " << kDt << "\n  scheme: " << scheme
    << "\n  checkpoint_interval: " << checkpoint << "\n  output: {gas_interval: " << gas_interval
    << "}\n"
    << "grid:\n  lower: [0.0, 0.0, 0.0]\n  upper: [0.2, 0.02, 0.02]\n  cells: [10, 1, 1]\n"
    << "dem:\n  insertion:\n    model: lattice\n    lattice:\n      count: [1, 2, 1]\n"
    << "      origin: [0.01, 0.005, 0.01]\n      spacing: [0.01, 0.01, 0.01]\n"
    << "  particle: {diameter: 2.0e-3, density: 1500.0}\n"
    << "cfd:\n  backend: prescribed\n"
    << "drying:\n  enabled: " << (drying ? "true" : "false") << "\n";
  return y.str();
}

// What the fake nodes saw, in order; the parallel scheme's DEM waits here for the CFD
// request of its step.
struct Log {
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::string> events;
  void add(const std::string& e) {
    {
      std::lock_guard lock(m);
      events.push_back(e);
    }
    cv.notify_all();
  }
  bool wait_for(const std::string& e, std::chrono::milliseconds timeout) {
    std::unique_lock lock(m);
    return cv.wait_for(lock, timeout,
                       [&] { return std::find(events.begin(), events.end(), e) != events.end(); });
  }
  bool has(const std::string& e) {
    std::lock_guard lock(m);
    return std::find(events.begin(), events.end(), e) != events.end();
  }
  std::vector<std::string> all() {
    std::lock_guard lock(m);
    return events;
  }
};

class FakeDem final : public wurster::node::NodeLogic {
 public:
  FakeDem(Log& log, bool wait_for_cfd) : log_(log), wait_for_cfd_(wait_for_cfd) {}
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DEM; }
  [[nodiscard]] std::vector<std::string> capabilities() const override { return {}; }
  v1::Ready init(const wurster::config::Config&) override {
    state_.set_count(2);
    for (int i = 0; i < 2; ++i) {
      state_.add_id(static_cast<std::uint64_t>(i) + 1);
      for (const double x : {0.01, 0.005 + 0.01 * i, 0.01}) state_.add_position(x);
      for (const double v : {kSpeed, 0.0, 0.0}) state_.add_velocity(v);
      state_.add_diameter(2e-3);
      state_.add_density(1500.0);
    }
    v1::Ready r;
    *r.mutable_particles() = state_;
    return r;
  }
  v1::Envelope handle(const v1::Envelope& req) override {
    const auto step = std::to_string(req.step());
    log_.add("dem " + step);
    if (wait_for_cfd_ && !log_.wait_for("cfd " + step, 5s)) {
      throw wurster::node::NodeError(
          "", "the cfd request of step " + step + " did not come while the DEM computed");
    }
    const auto& a = req.dem_advance();
    if (a.force_size() != 6) throw wurster::node::NodeError("dem_advance.force", "not 2 forces");
    for (int i = 0; i < 2; ++i) state_.set_position(3 * i, state_.position(3 * i) + kSpeed * kDt);
    log_.add("dem done " + step);
    v1::Envelope out;
    *out.mutable_particle_state() = state_;
    return out;
  }
  std::vector<std::string> checkpoint(const std::string& dir) override {
    wurster::node::StateWriter w;
    w.add_bytes("particles", state_.SerializeAsString());
    w.commit(fs::path(dir) / "dem.state");
    return {"dem.state"};
  }
  v1::Ready restore(const std::string& dir) override {
    const wurster::node::StateReader r(fs::path(dir) / "dem.state");
    state_.ParseFromString(r.bytes("particles"));
    v1::Ready out;
    *out.mutable_particles() = state_;
    return out;
  }
  v1::ParticleState state_;

 private:
  Log& log_;
  bool wait_for_cfd_;
};

class FakeCfd final : public wurster::node::NodeLogic {
 public:
  FakeCfd(Log& log, bool after_dem, std::uint64_t fail_at = 0)
      : log_(log), after_dem_(after_dem), fail_at_(fail_at) {}
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_CFD; }
  [[nodiscard]] std::vector<std::string> capabilities() const override { return {}; }
  v1::Ready init(const wurster::config::Config&) override {
    auto* g = gas_.mutable_grid();
    for (const double x : {0.0, 0.0, 0.0}) g->add_lower(x);
    for (const double x : {0.2, 0.02, 0.02}) g->add_upper(x);
    for (const std::uint32_t n : {10U, 1U, 1U}) g->add_cells(n);
    for (int c = 0; c < 10; ++c) {
      for (const double u : {1.0, 0.0, 0.0}) gas_.add_velocity(u);
      for (int d = 0; d < 3; ++d) gas_.add_pressure_gradient(0.0);
      gas_.add_temperature(330.0);
      gas_.add_vapour_fraction(0.0);
    }
    gas_.set_density(1.2);
    gas_.set_viscosity(1.8e-5);
    v1::Ready r;
    *r.mutable_gas() = gas_;
    return r;
  }
  v1::Envelope handle(const v1::Envelope& req) override {
    const auto step = std::to_string(req.step());
    log_.add("cfd " + step);
    if (req.step() == fail_at_ && fail_at_ > 0) {
      throw wurster::node::NodeError("cfd_advance.dt", "fake failure at step " + step);
    }
    if (after_dem_ && !log_.has("dem done " + step)) {
      throw wurster::node::NodeError("", "cfd request of step " + step + " before the DEM's");
    }
    // The cell the pellets occupy as the gas sees them.
    const auto& eps = req.cfd_advance().gas_fraction();
    for (int c = 0; c < eps.size(); ++c) {
      if (eps[c] < 1.0) log_.add("cfd " + step + " sees cell " + std::to_string(c));
    }
    v1::Envelope out;
    *out.mutable_gas_fields() = gas_;
    return out;
  }
  std::vector<std::string> checkpoint(const std::string& dir) override {
    wurster::node::StateWriter w;
    w.add_bytes("gas", gas_.SerializeAsString());
    w.commit(fs::path(dir) / "cfd.state");
    return {"cfd.state"};
  }
  v1::Ready restore(const std::string& dir) override {
    const wurster::node::StateReader r(fs::path(dir) / "cfd.state");
    gas_.ParseFromString(r.bytes("gas"));
    v1::Ready out;
    *out.mutable_gas() = gas_;
    return out;
  }

 private:
  Log& log_;
  bool after_dem_;
  std::uint64_t fail_at_;
  v1::GasFields gas_;
};

// `report`: what its Ready tells of its model (DryingState.report); none: a Ready without.
class FakeDrying final : public wurster::node::NodeLogic {
 public:
  explicit FakeDrying(Log& log, std::optional<v1::DryingReport> report = v1::DryingReport())
      : log_(log), report_(std::move(report)) {}
  [[nodiscard]] v1::Role role() const override { return v1::ROLE_DRYING; }
  [[nodiscard]] std::vector<std::string> capabilities() const override { return {}; }
  v1::Ready init(const wurster::config::Config&) override {
    v1::Ready r;
    r.mutable_drying()->set_count(0);
    if (report_) *r.mutable_drying()->mutable_report() = *report_;
    return r;
  }
  v1::Envelope handle(const v1::Envelope& req) override {
    const auto step = std::to_string(req.step());
    if (!log_.has("dem done " + step) || !log_.has("cfd " + step)) {
      throw wurster::node::NodeError(
          "", "drying request of step " + step + " before the DEM and the CFD had both advanced");
    }
    log_.add("drying " + step);
    const auto& a = req.drying_advance();
    v1::Envelope out;
    auto* s = out.mutable_drying_state();
    s->set_count(a.count());
    s->mutable_id()->CopyFrom(a.id());
    for (std::uint32_t i = 0; i < a.count(); ++i) {
      s->add_temperature(a.gas_temperature(static_cast<int>(i)));
      for (auto* f : {s->mutable_liquid_mass(), s->mutable_coating_mass(), s->mutable_heat_to_gas(),
                      s->mutable_vapour_to_gas()}) {
        f->Add(0.0);
      }
    }
    return out;
  }

 private:
  Log& log_;
  std::optional<v1::DryingReport> report_;
};

wurster::transport::ChannelOptions options(v1::Role role, const std::string& name) {
  wurster::transport::ChannelOptions o;
  o.role = role;
  o.name = name;
  return o;
}

// One run of the coupler with the given nodes; returns the exit code, the status lines in
// `status`.
int run_with(const std::string& yaml, const std::string& run_dir,
             std::vector<wurster::node::NodeLogic*> nodes, std::vector<std::string>& status,
             const std::string& restart = "") {
  const auto cfg = wurster::runconfig::parse_run_config(yaml, "<test>");
  std::vector<wurster::transport::ChannelOptions> node_opts;
  for (auto* n : nodes) {
    const char* name = n->role() == v1::ROLE_DEM   ? "dem-node"
                       : n->role() == v1::ROLE_CFD ? "cfd-node"
                                                   : "drying-node";
    node_opts.push_back(options(n->role(), name));
  }
  auto net = wurster::transport::make_inproc_network(
      nodes.size(), options(v1::ROLE_COUPLER, "coupler"), node_opts);
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    threads.emplace_back([&, i] {
      (void)wurster::node::serve(*net.nodes[i], *nodes[i], node_opts[i].name, stop, 10.0);
    });
  }
  std::mutex m;
  wc::Coupler coupler(cfg, *net.hub, run_dir, "test-run", [&](const std::string& line) {
    std::lock_guard lock(m);
    status.push_back(line);
  });
  if (!restart.empty()) coupler.set_restart(restart);
  const int rc = coupler.run(stop);
  stop = true;  // nodes the coupler could not tell stop on their own
  for (auto& t : threads) t.join();
  return rc;
}

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("run_loop_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The events of one kind ("dem 0", "cfd 0 sees cell 1", ...) in the order they came.
std::vector<std::string> starting_with(const std::vector<std::string>& all,
                                       const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : all) {
    if (e.rfind(prefix, 0) == 0) out.push_back(e);
  }
  return out;
}

TEST(RunLoop, SequentialAdvancesTheDemFirstAndTheGasSeesTheMovedPellets) {
  Log log;
  FakeDem dem(log, false);
  FakeCfd cfd(log, true);  // refuses a request of a step whose DEM reply has not come
  FakeDrying drying(log);
  std::vector<std::string> status;
  const int rc = run_with(config_yaml("sequential", 3 * kDt, 0.0, true), fresh_dir("seq"),
                          {&dem, &cfd, &drying}, status);
  ASSERT_EQ(rc, 0) << (status.empty() ? "" : status.back());
  const auto events = log.all();
  // Per step: the DEM, then the CFD, then drying (FakeDrying refuses it otherwise).
  EXPECT_EQ(starting_with(events, "drying"),
            (std::vector<std::string>{"drying 0", "drying 1", "drying 2"}));
  // The pellets start in cell 0 and the DEM moves them one cell per step: the gas of step
  // N sees them where the DEM step left them, in cell N + 1.
  EXPECT_EQ(starting_with(events, "cfd 0 sees"), std::vector<std::string>{"cfd 0 sees cell 1"});
  EXPECT_EQ(starting_with(events, "cfd 2 sees"), std::vector<std::string>{"cfd 2 sees cell 3"});
  EXPECT_EQ(status.back(), "done step=3 time=0.003");
}

TEST(RunLoop, ParallelAdvancesDemAndGasTogetherOnTheStartOfTheStep) {
  Log log;
  FakeDem dem(log, true);  // computes only once the CFD request of its step has come
  FakeCfd cfd(log, false);
  FakeDrying drying(log);
  std::vector<std::string> status;
  const int rc = run_with(config_yaml("parallel", 3 * kDt, 0.0, true), fresh_dir("par"),
                          {&dem, &cfd, &drying}, status);
  ASSERT_EQ(rc, 0) << (status.empty() ? "" : status.back());
  const auto events = log.all();
  EXPECT_EQ(starting_with(events, "drying"),
            (std::vector<std::string>{"drying 0", "drying 1", "drying 2"}));
  // The gas of step N sees the pellets where the step started: cell N.
  EXPECT_EQ(starting_with(events, "cfd 0 sees"), std::vector<std::string>{"cfd 0 sees cell 0"});
  EXPECT_EQ(starting_with(events, "cfd 2 sees"), std::vector<std::string>{"cfd 2 sees cell 2"});
}

TEST(RunLoop, ANodeErrorStopsTheRunWithItsMessageInBothSchemes) {
  for (const std::string scheme : {"sequential", "parallel"}) {
    Log log;
    FakeDem dem(log, false);
    FakeCfd cfd(log, false, /*fail_at=*/2);
    std::vector<std::string> status;
    const int rc =
        run_with(config_yaml(scheme, 5 * kDt), fresh_dir("error_" + scheme), {&dem, &cfd}, status);
    EXPECT_EQ(rc, wurster::node::kExitFailure) << scheme;
    ASSERT_FALSE(status.empty());
    EXPECT_EQ(status.back(),
              "failed process=cfd-node step=2 message=cfd-node: fake failure at step 2")
        << scheme;
    EXPECT_FALSE(log.has("dem 3")) << scheme << ": the run went on after the error";
  }
}

// The coupler takes what the drying model carries from drying-node's Ready, not from the
// config (whose drying.model is lumped_heat here, the default, which grows no coating).
TEST(RunLoop, TheDryingNodesReadyDecidesTheCoatingReport) {
  for (const double density : {0.0, 1100.0}) {
    Log log;
    FakeDem dem(log, false);
    FakeCfd cfd(log, false);
    v1::DryingReport report;
    report.set_coating_density(density);
    FakeDrying drying(log, report);
    std::vector<std::string> status;
    const std::string dir = fresh_dir("coating_" + std::to_string(density > 0));
    ASSERT_EQ(
        run_with(config_yaml("sequential", 3 * kDt, 0.0, true), dir, {&dem, &cfd, &drying}, status),
        0)
        << status.back();
    EXPECT_EQ(fs::exists(fs::path(dir) / "coating.csv"), density > 0.0) << density;
  }
}

TEST(RunLoop, ADryingReadyWithoutItsReportStopsTheRunNamingIt) {
  Log log;
  FakeDem dem(log, false);
  FakeCfd cfd(log, false);
  FakeDrying drying(log, std::nullopt);
  std::vector<std::string> status;
  const int rc = run_with(config_yaml("sequential", 3 * kDt, 0.0, true), fresh_dir("no_report"),
                          {&dem, &cfd, &drying}, status);
  EXPECT_EQ(rc, wurster::node::kExitFailure);
  ASSERT_FALSE(status.empty());
  EXPECT_NE(status.back().find("process=drying-node"), std::string::npos) << status.back();
  EXPECT_NE(status.back().find("drying_state.report"), std::string::npos) << status.back();
  EXPECT_FALSE(log.has("drying 0"));
}

TEST(RunLoop, RestartFromACheckpointEndsAsTheUninterruptedRunInBothSchemes) {
  for (const std::string scheme : {"sequential", "parallel"}) {
    // Uninterrupted: 4 steps, a checkpoint after step 2.
    const std::string whole = fresh_dir("whole_" + scheme);
    Log log1;
    FakeDem dem1(log1, false);
    FakeCfd cfd1(log1, false);
    std::vector<std::string> status1;
    ASSERT_EQ(run_with(config_yaml(scheme, 4 * kDt, 2 * kDt), whole, {&dem1, &cfd1}, status1), 0)
        << scheme;
    const fs::path cp = wurster::node::checkpoint_dir(whole, 2);
    ASSERT_TRUE(fs::exists(cp / "coupler.state")) << cp;
    // The same run continued from that checkpoint, in a copy of the run folder whose
    // later rows it must cut away and compute again.
    const std::string again = fresh_dir("again_" + scheme);
    fs::copy(whole, again, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    Log log2;
    FakeDem dem2(log2, false);
    FakeCfd cfd2(log2, false);
    std::vector<std::string> status2;
    ASSERT_EQ(run_with(config_yaml(scheme, 4 * kDt, 2 * kDt), again, {&dem2, &cfd2}, status2,
                       wurster::node::checkpoint_dir(again, 2).string()),
              0)
        << scheme << ": " << status2.back();
    EXPECT_NE(std::find(status2.begin(), status2.end(), "restarted step=2"), status2.end());
    EXPECT_FALSE(log2.has("dem 1")) << scheme << ": steps before the checkpoint computed again";
    EXPECT_TRUE(log2.has("dem 3"));
    EXPECT_EQ(dem2.state_.SerializeAsString(), dem1.state_.SerializeAsString()) << scheme;
    const std::string rows = read_text(fs::path(whole) / "exchange.csv");
    EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 6) << rows;  // header + 5 frames
    EXPECT_EQ(read_text(fs::path(again) / "exchange.csv"), rows) << scheme;
  }
}

// The frame times an .xmf lists (its <Time Value="..."/> lines), in order.
std::vector<double> xmf_times(const fs::path& xmf) {
  const std::string text = read_text(xmf);
  const std::string tag = "<Time Value=\"";
  std::vector<double> out;
  for (auto at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) {
    out.push_back(std::stod(text.substr(at + tag.size())));
  }
  return out;
}

// run.output.gas_interval = 2 output intervals: gas.h5 holds every second frame from the
// first, particles.h5 every frame; a restart from a checkpoint between two gas frames
// keeps that schedule (it counts the gas frames the checkpoint kept).
TEST(RunLoop, GasFramesEveryGasIntervalAlsoAfterARestart) {
  const std::string yaml = config_yaml("sequential", 6 * kDt, 3 * kDt, false, 2 * kDt);
  const std::string whole = fresh_dir("gas_interval");
  Log log1;
  FakeDem dem1(log1, false);
  FakeCfd cfd1(log1, false);
  std::vector<std::string> status1;
  ASSERT_EQ(run_with(yaml, whole, {&dem1, &cfd1}, status1), 0) << status1.back();
  const auto particle_times = xmf_times(fs::path(whole) / "particles.xmf");
  const auto gas_times = xmf_times(fs::path(whole) / "gas.xmf");
  ASSERT_EQ(particle_times.size(), 7U);  // t = 0, 1, ..., 6 ms
  ASSERT_EQ(gas_times.size(), 4U);       // t = 0, 2, 4, 6 ms
  for (std::size_t k = 0; k < gas_times.size(); ++k) {
    // The times are written with 17 digits: k * 2 ms up to round-off of the step count.
    EXPECT_NEAR(gas_times[k], static_cast<double>(2 * k) * kDt, 1e-12) << k;
  }
  const std::string again = fresh_dir("gas_interval_again");
  fs::copy(whole, again, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  Log log2;
  FakeDem dem2(log2, false);
  FakeCfd cfd2(log2, false);
  std::vector<std::string> status2;
  ASSERT_EQ(run_with(yaml, again, {&dem2, &cfd2}, status2,
                     wurster::node::checkpoint_dir(again, 3).string()),
            0)
      << status2.back();
  EXPECT_NE(std::find(status2.begin(), status2.end(), "restarted step=3"), status2.end());
  EXPECT_EQ(xmf_times(fs::path(again) / "gas.xmf"), gas_times);
  EXPECT_EQ(xmf_times(fs::path(again) / "particles.xmf"), particle_times);
}

// Every run.scheme choice of the schema is registered, with a doc, and nothing else is.
TEST(SchemeRegistry, EveryChoiceOfRunSchemeIsRegisteredWithItsDoc) {
  wc::SchemeRegistry reg;
  wc::register_builtin_schemes(reg);
  const auto* key = wurster::runconfig::run_schema().find("run.scheme");
  ASSERT_NE(key, nullptr);
  std::vector<std::string> names;
  for (const auto& e : reg.entries()) {
    names.push_back(e.name);
    EXPECT_GT(e.doc.size(), 40U) << e.name;
    ASSERT_NE(e.factory, nullptr) << e.name;
    EXPECT_NE(e.factory(), nullptr) << e.name;
  }
  EXPECT_EQ(names, key->choices);
  try {
    (void)reg.create("staggered");
    FAIL() << "an unknown scheme was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run.scheme: unknown coupling scheme 'staggered'; "
                                         "valid: sequential, parallel"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(reg.add(wc::sequential_scheme()), std::logic_error);
}

// timings.csv's rows: the parts in their fixed order, then the named phases by name; the
// checkpoint's 14 values restore every part and return the wall time before the restart.
TEST(Timings, RowsInOrderWithNamedPhasesAndTheCheckpointRoundTrip) {
  wc::Timings t;
  t.dem = 1;
  t.cfd = 2;
  t.drying = 3;
  t.exchange = 4;
  t.output = 5;
  t.checkpoint = 6;
  t.total = 7;
  t.mapping = 8;
  t.drag = 9;
  t.dem_busy = 10;
  t.cfd_busy = 11;
  t.drying_busy = 12;
  t.side_by_side = 13;
  t.steps = 14;
  t.phases["dem.contacts"] = 0.5;
  const auto rows = wc::timing_rows(t);
  ASSERT_EQ(rows.size(), 14U);
  EXPECT_EQ(rows[0], (std::pair<std::string, double>{"dem", 1}));
  EXPECT_EQ(rows[12], (std::pair<std::string, double>{"dem_cfd_side_by_side", 13}));
  EXPECT_EQ(rows[13], (std::pair<std::string, double>{"dem.contacts", 0.5}));
  const auto saved = wc::timings_state(t, 60, 70);
  ASSERT_EQ(saved.size(), 14U);
  wc::Timings back;
  EXPECT_EQ(wc::restore_timings(back, saved), 70);
  EXPECT_EQ(back.checkpoint, 60);
  EXPECT_EQ(back.side_by_side, 13);
  EXPECT_EQ(back.steps, 14U);
  EXPECT_EQ(back.drying_busy, 12);
  EXPECT_EQ(back.dem, 1);
}

}  // namespace
