// State files and checkpoint manifests (libs/node/checkpoint.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>

#include "wurster/node/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace wurster::node;

namespace {

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("wurster_checkpoint_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void flip_byte(const fs::path& p, std::size_t at) {
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(at));
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x10);
  f.seekp(static_cast<std::streamoff>(at));
  f.write(&c, 1);
}

}  // namespace

TEST_F(CheckpointTest, StateFileRoundTripIsBitExact) {
  const std::vector<double> x{0.1, -0.0, std::numeric_limits<double>::denorm_min(),
                              std::numeric_limits<double>::infinity(), 1.0 / 3.0};
  const std::vector<std::uint64_t> ids{0, 7, ~std::uint64_t{0}};
  StateWriter w;
  w.add("x", x);
  w.add("ids", ids);
  w.add("t", 2.5);
  w.add_u64("step", 42);
  w.add_bytes("blob", std::string("a\0b", 3));
  w.add("empty", std::vector<double>{});
  const auto size = w.commit(dir_ / "s.state");
  EXPECT_EQ(size, fs::file_size(dir_ / "s.state"));
  EXPECT_FALSE(fs::exists(dir_ / "s.state.tmp"));
  const StateReader r(dir_ / "s.state");
  const auto y = r.f64("x");
  ASSERT_EQ(y.size(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(std::signbit(y[i]), std::signbit(x[i]));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(y[i]), std::bit_cast<std::uint64_t>(x[i])) << i;
  }
  EXPECT_EQ(r.u64("ids"), ids);
  EXPECT_EQ(r.scalar("t"), 2.5);
  EXPECT_EQ(r.scalar_u64("step"), 42U);
  EXPECT_EQ(r.bytes("blob"), std::string("a\0b", 3));
  EXPECT_TRUE(r.f64("empty").empty());
  EXPECT_THROW((void)r.f64("ids"), CheckpointError);      // wrong type
  EXPECT_THROW((void)r.f64("missing"), CheckpointError);  // absent
}

namespace {
struct Three {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
};
}  // namespace

TEST_F(CheckpointTest, FieldListsRoundTripAndFixedLengthsAreChecked) {
  // One list names the order for writing and reading; rows of records share one entry.
  constexpr DoubleFields<Three, 3> kOrder = {&Three::c, &Three::a, &Three::b};
  const std::vector<Three> rows{{1.0, 2.0, 3.0}, {-0.0, 1.0 / 3.0, 1e-310}};
  std::vector<double> packed;
  for (const auto& t : rows) pack_fields(t, kOrder, packed);
  EXPECT_EQ(packed, (std::vector<double>{3.0, 1.0, 2.0, 1e-310, -0.0, 1.0 / 3.0}));
  StateWriter w;
  w.add("rows", packed);
  w.commit(dir_ / "s.state");
  const StateReader r(dir_ / "s.state");
  const auto v = r.f64("rows", 3 * rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Three t;
    unpack_fields(v, 3 * i, kOrder, t);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(t.a), std::bit_cast<std::uint64_t>(rows[i].a)) << i;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(t.b), std::bit_cast<std::uint64_t>(rows[i].b)) << i;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(t.c), std::bit_cast<std::uint64_t>(rows[i].c)) << i;
  }
  Three past_end;
  EXPECT_THROW(unpack_fields(v, 4, kOrder, past_end), std::out_of_range);
  try {
    (void)r.f64("rows", 9);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("s.state"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'rows' has 6 values, expected 9"), std::string::npos) << msg;
  }
}

TEST_F(CheckpointTest, DamagedOrTruncatedStateFileIsRefused) {
  StateWriter w;
  w.add("x", std::vector<double>(100, 1.0));
  w.commit(dir_ / "s.state");
  flip_byte(dir_ / "s.state", 200);
  try {
    const StateReader r(dir_ / "s.state");
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  w.commit(dir_ / "t.state");
  fs::resize_file(dir_ / "t.state", 300);
  EXPECT_THROW(StateReader(dir_ / "t.state"), CheckpointError);
}

TEST_F(CheckpointTest, CheckpointCountsOnlyWithACompleteManifest) {
  const fs::path a = checkpoint_dir(dir_, 100), b = checkpoint_dir(dir_, 200);
  EXPECT_EQ(a.filename(), "step-000000000100");
  for (const auto& d : {a, b}) {
    fs::create_directories(d);
    StateWriter w;
    w.add("v", std::vector<double>{1, 2, 3});
    w.commit(d / "dem.state");
  }
  // Only 100 has its manifest: 200 was being written when the run stopped.
  write_manifest(a, 100, 0.1, {describe_file(a, "dem.state")});
  std::vector<std::string> skipped;
  auto found = latest_checkpoint(dir_, &skipped);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->step, 100U);
  EXPECT_EQ(found->time, 0.1);
  ASSERT_EQ(skipped.size(), 1U);
  EXPECT_NE(skipped[0].find("no MANIFEST"), std::string::npos);
  write_manifest(b, 200, 0.2, {describe_file(b, "dem.state")});
  EXPECT_EQ(latest_checkpoint(dir_)->step, 200U);
  // A file changed or missing after the manifest: the checkpoint does not count.
  flip_byte(b / "dem.state", 20);
  std::string why;
  EXPECT_FALSE(verify_checkpoint(b, &why));
  EXPECT_NE(why.find("differs from MANIFEST"), std::string::npos) << why;
  EXPECT_EQ(latest_checkpoint(dir_)->step, 100U);
  fs::remove(a / "dem.state");
  EXPECT_FALSE(verify_checkpoint(a, &why));
  EXPECT_NE(why.find("missing"), std::string::npos) << why;
  EXPECT_FALSE(latest_checkpoint(dir_));
}

TEST_F(CheckpointTest, PruneKeepsTheNewestComplete) {
  for (std::uint64_t s : {10, 20, 30, 40}) {
    const fs::path d = checkpoint_dir(dir_, s);
    fs::create_directories(d);
    StateWriter w;
    w.add_u64("s", s);
    w.commit(d / "c.state");
    if (s != 40) {
      write_manifest(d, s, 0.0, {describe_file(d, "c.state")});
    }
  }
  prune_checkpoints(dir_, 2);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_ / "checkpoints")) {
    left.push_back(e.path().filename().string());
  }
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"step-000000000020", "step-000000000030"}));
}
