// A coupled cfd-node over ranks (CfdNode with CellRanks, docs/parallel-cfd.md), the ranks
// as threads of this process over an in-process CellRanks: every rank's Ready and replies
// hold its own z-planes, and put together they are bitwise those of one process. Bitwise
// because without mpirun every rank's backend solves the pressure with the kernel's own CG
// (no hypre), so stage 1 (allgather to the whole grid, advance it, cut the own planes) does
// exactly the one process's arithmetic on every rank; what is tested is the dealing out and
// putting together, and the checkpoint that restarts on another rank count.
#include <gtest/gtest.h>
#include <unistd.h>

#include <barrier>
#include <cmath>
#include <filesystem>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>

#include "wurster/cfd/cell_ranks.hpp"
#include "wurster/cfd/cfd_node.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;
namespace wc = wurster::cfd;
namespace v1 = wurster::v1;

namespace {

// The STREA-1 bowl and tube blocked on a coarse grid (solid cells, and wall faces of the
// tube on several planes), air through the distributor; one thread per backend.
constexpr const char* kVessel = R"(run:
  end_time: 0.003
  coupling_dt: 1.0e-3
  output_interval: 1.0e-3
geometry:
  vessel: strea1
  strea1: {distributor: flat, closed_top: false}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.40], cells: [8, 8, 13]}
dem:
  insertion:
    model: lattice
    lattice: {count: [2, 2, 2], origin: [-0.01, -0.01, 0.05], spacing: [0.01, 0.01, 0.01]}
cfd:
  backend: fv
  fv:
    threads: 1
    inlet_1: {flow_rate: 20.0, inner_radius: 0.0, outer_radius: 0.06}
)";

// Ranks as threads: allgather through one buffer between barriers.
struct ThreadHub {
  explicit ThreadHub(int n) : size(n), sync(n) {}
  int size;
  std::barrier<> sync;
  std::mutex mutex;
  std::vector<double> buffer;
};

class ThreadRanks final : public wc::CellRanks {
 public:
  ThreadRanks(ThreadHub& hub, int rank) : hub_(hub), me_(rank) {}
  [[nodiscard]] int rank() const override { return me_; }
  [[nodiscard]] int size() const override { return hub_.size; }
  void allgather(std::vector<double>& values, const std::vector<int>& counts) override {
    const auto me = static_cast<std::size_t>(me_);
    std::ptrdiff_t at = 0;
    for (std::size_t r = 0; r < me; ++r) at += counts[r];
    {
      const std::lock_guard<std::mutex> lock(hub_.mutex);
      hub_.buffer.resize(values.size());  // the same size on every rank
    }
    hub_.sync.arrive_and_wait();
    std::copy_n(values.begin() + at, counts[me], hub_.buffer.begin() + at);
    hub_.sync.arrive_and_wait();
    values = hub_.buffer;
    hub_.sync.arrive_and_wait();  // nobody refills the buffer before all have read it
    sent_ += sizeof(double) * static_cast<std::uint64_t>(counts[me]) *
             static_cast<std::uint64_t>(hub_.size - 1);
  }
  [[nodiscard]] std::uint64_t bytes_sent() const override { return sent_; }

 private:
  ThreadHub& hub_;
  int me_;
  std::uint64_t sent_ = 0;
};

// Runs f(rank) on n threads at once.
void on_ranks(int n, const std::function<void(int)>& f) {
  std::vector<std::thread> t;
  t.reserve(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) t.emplace_back(f, r);
  for (auto& x : t) x.join();
}

// Coupling fields that vary from cell to cell (a bed thinning upwards, drag with it).
v1::CfdAdvance request_on(const v1::GridDescriptor& grid) {
  const auto n = static_cast<int>(wurster::messages::cell_count(grid));
  v1::CfdAdvance a;
  a.set_dt(1e-3);
  *a.mutable_grid() = grid;
  for (int c = 0; c < n; ++c) {
    const double eps = 0.6 + 0.4 * std::fmod(0.37 * c, 1.0);
    a.add_gas_fraction(eps);
    a.add_drag_implicit(50.0 * (1.0 - eps));
    for (int d = 0; d < 3; ++d) a.add_drag_explicit(d == 2 ? 20.0 * (1.0 - eps) : 0.0);
  }
  return a;
}

// The cells of `planes` of every per-cell array of a whole-grid request, as the coupler
// deals them out.
v1::CfdAdvance piece_of(v1::CfdAdvance whole, const v1::PlaneRange& planes) {
  const std::uint64_t plane = std::uint64_t{whole.grid().cells(0)} * whole.grid().cells(1);
  const std::uint64_t cells = plane * whole.grid().cells(2);
  for (const auto& a : wurster::messages::cell_arrays(whole)) {
    const auto w = static_cast<std::uint64_t>(a.values->size()) / cells;
    std::vector<double> v(
        a.values->begin() + static_cast<int>(w * plane * planes.first()),
        a.values->begin() + static_cast<int>(w * plane * (planes.first() + planes.count())));
    a.values->Assign(v.begin(), v.end());
  }
  *whole.mutable_planes() = planes;
  return whole;
}

// The ranks' per-cell arrays one after the other (rank order is plane order).
std::vector<std::vector<double>> joined(std::vector<v1::GasFields> pieces) {
  std::vector<std::vector<double>> out;
  for (auto& g : pieces) {
    const auto arrays = wurster::messages::cell_arrays(g);
    out.resize(arrays.size());
    for (std::size_t k = 0; k < arrays.size(); ++k) {
      out[k].insert(out[k].end(), arrays[k].values->begin(), arrays[k].values->end());
    }
  }
  return out;
}

std::vector<std::vector<double>> arrays_of(v1::GasFields g) {
  std::vector<std::vector<double>> out;
  for (const auto& a : wurster::messages::cell_arrays(g)) {
    out.emplace_back(a.values->begin(), a.values->end());
  }
  return out;
}

// The pieces are the whole one's: planes tiling the grid, arrays, solid cells, wall faces;
// the balance only from rank 0.
void expect_same(const v1::GasFields& whole, const std::vector<v1::GasFields>& pieces,
                 const std::string& what) {
  std::uint32_t next = 0;
  std::vector<std::uint32_t> solid, walls;
  for (std::size_t r = 0; r < pieces.size(); ++r) {
    ASSERT_TRUE(pieces[r].has_planes()) << what << ", rank " << r;
    EXPECT_EQ(pieces[r].planes().first(), next) << what << ", rank " << r;
    next += pieces[r].planes().count();
    EXPECT_EQ(pieces[r].has_balance(), r == 0 && whole.has_balance()) << what << ", rank " << r;
    solid.insert(solid.end(), pieces[r].solid_cell().begin(), pieces[r].solid_cell().end());
    walls.insert(walls.end(), pieces[r].wall_face().begin(), pieces[r].wall_face().end());
    EXPECT_NO_THROW(wurster::messages::validate(pieces[r])) << what << ", rank " << r;
  }
  EXPECT_EQ(next, whole.grid().cells(2)) << what;
  EXPECT_EQ(joined(pieces), arrays_of(whole)) << what << ": the arrays differ";
  EXPECT_EQ(solid, std::vector<std::uint32_t>(whole.solid_cell().begin(), whole.solid_cell().end()))
      << what;
  EXPECT_EQ(walls, std::vector<std::uint32_t>(whole.wall_face().begin(), whole.wall_face().end()))
      << what;
  if (pieces[0].has_balance()) {
    EXPECT_EQ(pieces[0].balance().SerializeAsString(), whole.balance().SerializeAsString()) << what;
  }
}

}  // namespace

TEST(CfdRanks, ThreeRanksGiveTheOneProcessGasBitwiseAndRestartOnTwo) {
  const auto cfg = wurster::runconfig::parse_run_config(kVessel, "<test>");
  std::ostringstream log;
  wc::CfdNode one(log);
  const v1::Ready ready = one.init(cfg);
  ASSERT_GT(ready.gas().solid_cell_size(), 0);
  ASSERT_GT(ready.gas().wall_face_size(), 0);
  const v1::CfdAdvance whole = request_on(ready.gas().grid());
  std::vector<v1::GasFields> replies;
  const fs::path dir = fs::temp_directory_path() / ("cfd_ranks_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "whole");
  fs::create_directories(dir / "ranked");
  for (int s = 0; s < 3; ++s) {
    v1::Envelope env;
    *env.mutable_cfd_advance() = whole;
    replies.push_back(one.handle(env).gas_fields());
  }
  ASSERT_EQ(one.checkpoint((dir / "whole").string()), std::vector<std::string>{"cfd.state"});

  constexpr int kRanks = 3;  // 13 planes: 5, 4, 4
  ThreadHub hub(kRanks);
  std::vector<v1::GasFields> readies(kRanks);
  std::vector<std::vector<v1::GasFields>> got(3, std::vector<v1::GasFields>(kRanks));
  std::vector<std::vector<std::string>> files(kRanks);
  std::vector<std::string> summaries(kRanks);
  on_ranks(kRanks, [&](int r) {
    ThreadRanks ranks(hub, r);
    std::ostringstream rank_log;
    wc::CfdNode node(rank_log, &ranks);
    EXPECT_EQ(node.rank(), static_cast<std::uint32_t>(r));
    EXPECT_EQ(node.rank_count(), static_cast<std::uint32_t>(kRanks));
    const auto me = static_cast<std::size_t>(r);
    readies[me] = node.init(cfg).gas();
    for (int s = 0; s < 3; ++s) {
      v1::Envelope env;
      *env.mutable_cfd_advance() = piece_of(whole, readies[me].planes());
      got[static_cast<std::size_t>(s)][me] = node.handle(env).gas_fields();
    }
    files[me] = node.checkpoint((dir / "ranked").string());
    summaries[me] = node.summary();
    if (r != 0) {
      EXPECT_TRUE(rank_log.str().empty()) << "rank " << r << " logged";
    }
  });
  expect_same(ready.gas(), readies, "ready");
  EXPECT_EQ(readies[0].planes().count(), 5u);
  for (std::size_t s = 0; s < 3; ++s) {
    expect_same(replies[s], got[s], "step " + std::to_string(s + 1));
  }
  EXPECT_EQ(files[0], std::vector<std::string>{"cfd.state"});
  EXPECT_TRUE(files[1].empty() && files[2].empty()) << "only rank 0 writes the checkpoint";
  EXPECT_NE(summaries[1].find("z-planes 5 to 8"), std::string::npos) << summaries[1];

  // The ranked checkpoint (the whole gas, rank 0's) continues on 2 ranks as the one
  // process's does on one.
  v1::Envelope next;
  *next.mutable_cfd_advance() = whole;
  wc::CfdNode again(log);
  (void)again.init(cfg);
  const v1::GasFields restored = again.restore((dir / "whole").string()).gas();
  const v1::GasFields after = again.handle(next).gas_fields();
  ThreadHub hub2(2);
  std::vector<v1::GasFields> restored_pieces(2), after_pieces(2);
  on_ranks(2, [&](int r) {
    ThreadRanks ranks(hub2, r);
    std::ostringstream rank_log;
    wc::CfdNode node(rank_log, &ranks);
    (void)node.init(cfg);
    const auto me = static_cast<std::size_t>(r);
    restored_pieces[me] = node.restore((dir / "ranked").string()).gas();
    v1::Envelope env;
    *env.mutable_cfd_advance() = piece_of(whole, restored_pieces[me].planes());
    after_pieces[me] = node.handle(env).gas_fields();
  });
  expect_same(restored, restored_pieces, "restored on 2 ranks");
  expect_same(after, after_pieces, "the step after the restart on 2 ranks");
  fs::remove_all(dir);
}

TEST(CfdRanks, ARequestForOtherPlanesIsRefusedNamingTheField) {
  const auto cfg = wurster::runconfig::parse_run_config(kVessel, "<test>");
  std::ostringstream log;
  wc::CfdNode whole(log);
  const v1::GridDescriptor grid = whole.init(cfg).gas().grid();
  v1::Envelope env;
  v1::PlaneRange planes;
  planes.set_first(0);
  planes.set_count(4);
  *env.mutable_cfd_advance() = piece_of(request_on(grid), planes);
  try {
    (void)whole.handle(env);
    ADD_FAILURE() << "a piece was served by a cfd-node of the whole grid";
  } catch (const wurster::node::NodeError& e) {
    EXPECT_EQ(e.field(), "cfd_advance.planes");
  }
}
