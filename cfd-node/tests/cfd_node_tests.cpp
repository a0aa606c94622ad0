// cfd-node's protocol side (CfdNode), the diagnostics by topic, and the standalone driver.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "wurster/cfd/cfd_node.hpp"
#include "wurster/cfd/fv_backend.hpp"
#include "wurster/cfd/standalone.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;
namespace wc = wurster::cfd;
using Topic = wurster::cfd::Diagnostic::Topic;

namespace {

// Uniform prescribed gas on a 2 x 2 x 2 grid (tall enough for the default pellet lattice,
// which the config checks); 4 coupling steps.
constexpr const char* kPrescribed = R"(run:
  end_time: 0.004
  coupling_dt: 1.0e-3
  output_interval: 1.0e-3
grid: {lower: [-0.05, -0.05, 0.0], upper: [0.05, 0.05, 0.2], cells: [2, 2, 2]}
cfd:
  backend: prescribed
  prescribed: {velocity: [0.0, 0.0, 1.5]}
)";

wurster::v1::CfdAdvance advance_on(const wurster::v1::GridDescriptor& grid) {
  wurster::v1::CfdAdvance a;
  a.set_dt(1e-3);
  *a.mutable_grid() = grid;
  a.mutable_gas_fraction()->Resize(8, 1.0);
  a.mutable_drag_implicit()->Resize(8, 0.0);
  a.mutable_drag_explicit()->Resize(24, 0.0);
  return a;
}

fs::path case_file(const std::string& name, const std::string& yaml) {
  fs::path dir =
      fs::temp_directory_path() / ("cfd_node_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "case.yaml") << yaml;
  return dir;
}

}  // namespace

TEST(CfdNode, ServesTheBackendsFieldsOnTheGridItReported) {
  std::ostringstream log;
  wc::CfdNode node(log);
  const auto ready = node.init(wurster::runconfig::parse_run_config(kPrescribed, "<test>"));
  ASSERT_EQ(ready.gas().grid().cells(0), 2u);
  wurster::v1::Envelope request;
  *request.mutable_cfd_advance() = advance_on(ready.gas().grid());
  const auto reply = node.handle(request);
  ASSERT_TRUE(reply.has_gas_fields());
  ASSERT_EQ(reply.gas_fields().velocity_size(), 24);
  EXPECT_EQ(reply.gas_fields().velocity(2), 1.5);  // the prescribed z-velocity of cell 0
  EXPECT_TRUE(log.str().empty()) << log.str();     // the prescribed gas has no split to log
}

TEST(CfdNode, RefusesOtherPayloadsAndAnotherGridNamingTheField) {
  std::ostringstream log;
  wc::CfdNode node(log);
  const auto ready = node.init(wurster::runconfig::parse_run_config(kPrescribed, "<test>"));
  wurster::v1::Envelope dem;
  dem.mutable_dem_advance();
  try {
    (void)node.handle(dem);
    ADD_FAILURE() << "a dem_advance was served";
  } catch (const wurster::node::NodeError& e) {
    EXPECT_EQ(e.field(), "envelope.payload");
  }
  wurster::v1::Envelope other;
  *other.mutable_cfd_advance() = advance_on(ready.gas().grid());
  other.mutable_cfd_advance()->mutable_grid()->set_cells(0, 3);
  try {
    (void)node.handle(other);
    ADD_FAILURE() << "another grid was served";
  } catch (const wurster::node::NodeError& e) {
    EXPECT_EQ(e.field(), "cfd_advance.grid");
  }
}

TEST(CfdDiagnostics, FvSectionsComeByTopicInOrder) {
  const auto cfg = wurster::runconfig::parse_run_config(R"(
grid: {lower: [-0.05, -0.05, 0.0], upper: [0.05, 0.05, 0.2], cells: [4, 4, 4]}
cfd: {backend: fv, fv: {inlet_1: {flow_rate: 1.0, inner_radius: 0.0, outer_radius: 0.05}}}
)",
                                                        "<test>");
  wc::FvBackend backend;
  (void)backend.init(cfg);
  const auto d = backend.diagnostics();
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d.front().topic, Topic::kSolver);
  EXPECT_EQ(d.front().text.rfind("fv: t = ", 0), 0u) << d.front().text;
  std::string all;
  for (const auto& x : d) all += x.text;
  EXPECT_EQ(backend.summary(), all);
  // Selecting a topic gives that section alone.
  const std::string drop = backend.summary({Topic::kPressureDrop});
  EXPECT_EQ(drop.rfind("fv: pressure drop bottom-to-outlet", 0), 0u) << drop;
  EXPECT_EQ(drop.find('\n'), drop.size() - 1) << drop;               // one line
  EXPECT_TRUE(backend.summary({Topic::kDistributorSplit}).empty());  // no distributor here
}

TEST(CfdStandalone, RunsTheBackendWithTheOverridesApplied) {
  const fs::path dir = case_file("set", kPrescribed);
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const int rc = wc::run_standalone((dir / "case.yaml").string(), (dir / "out").string(),
                                    {"run.end_time=0.002"});
  const std::string err = testing::internal::GetCapturedStderr();
  (void)testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << err;
  EXPECT_TRUE(fs::exists(dir / "out" / "gas.h5"));
  // One line per output time: 2 with the override (the file's end time would give 4).
  std::size_t lines = 0;
  for (std::size_t at = err.find("cfd-node: t = "); at != std::string::npos;
       at = err.find("cfd-node: t = ", at + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 2u) << err;
  EXPECT_NE(err.find("cfd-node: t = 0.002 s"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(CfdStandalone, BadOverrideIsAConfigErrorNamingTheKey) {
  const fs::path dir = case_file("bad", kPrescribed);
  testing::internal::CaptureStderr();
  const int rc = wc::run_standalone((dir / "case.yaml").string(), (dir / "out").string(),
                                    {"cfd.backend=lattice-boltzmann"});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("cfd.backend"), std::string::npos) << err;
  EXPECT_NE(err.find("lattice-boltzmann"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}
