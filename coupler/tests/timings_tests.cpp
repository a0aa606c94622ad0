// The phase timings' plumbing: a node's step reply carries each phase's share of the step
// (libs/node add_phase_seconds), the coupler sums them per role (add_phases), keeps them
// through a checkpoint (encode/decode_phases) and writes them to timings.csv with the
// segment column (write_timings_csv).
#include <gtest/gtest.h>

#include <sstream>

#include "wurster/coupler/coupler.hpp"
#include "wurster/node/node_runtime.hpp"

namespace wc = wurster::coupler;
namespace wn = wurster::node;

TEST(PhaseSeconds, ReplyCarriesTheStepsShareOfEachPhase) {
  wurster::v1::Envelope reply;
  // A solver's cumulative phases before and after one step; "walls" is new in `after`.
  wn::add_phase_seconds(reply, {{"pairs", 1.0}, {"other", 0.5}},
                        {{"pairs", 1.25}, {"other", 0.5}, {"walls", 0.125}});
  const auto& p = reply.phase_seconds();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.at("pairs"), 0.25);  // binary fractions: exact
  EXPECT_EQ(p.at("other"), 0.0);
  EXPECT_EQ(p.at("walls"), 0.125);
  // A solver that reset its counters does not give negative time.
  wurster::v1::Envelope reset;
  wn::add_phase_seconds(reset, {{"pairs", 2.0}}, {{"pairs", 0.5}});
  EXPECT_EQ(reset.phase_seconds().at("pairs"), 0.0);
}

TEST(PhaseSeconds, CouplerSumsThemPerRole) {
  wc::Timings t;
  wurster::v1::Envelope dem, cfd;
  (*dem.mutable_phase_seconds())["pairs"] = 0.25;
  (*cfd.mutable_phase_seconds())["pressure"] = 0.5;
  for (int step = 0; step < 4; ++step) {
    wc::add_phases(t, "dem", dem.phase_seconds());
    wc::add_phases(t, "cfd", cfd.phase_seconds());
  }
  ASSERT_EQ(t.phases.size(), 2u);
  EXPECT_EQ(t.phases.at("dem.pairs"), 1.0);
  EXPECT_EQ(t.phases.at("cfd.pressure"), 2.0);
}

TEST(PhaseSeconds, CheckpointTextRoundTripsBitwise) {
  const std::map<std::string, double> phases{
      {"dem.neighbor", 0.1}, {"cfd.pressure", 1.0 / 3.0}, {"cfd.other", 1e-300}};
  EXPECT_EQ(wc::decode_phases(wc::encode_phases(phases)), phases);
  EXPECT_TRUE(wc::decode_phases("").empty());
  EXPECT_THROW((void)wc::decode_phases("dem.pairs 1.0\n"), std::invalid_argument);
  EXPECT_THROW((void)wc::decode_phases("dem.pairs\t1.0x\n"), std::invalid_argument);
}

TEST(TimingsCsv, SegmentColumnIsTheRunLessTheRestartedState) {
  wc::Timings at_start, t;
  at_start.dem = 3.0;
  at_start.total = 10.0;
  at_start.phases["dem.pairs"] = 1.0;
  t = at_start;
  t.dem = 5.0;
  t.total = 14.0;
  t.phases["dem.pairs"] = 1.5;
  t.phases["cfd.pressure"] = 0.25;  // first seen after the restart
  std::ostringstream os;
  wc::write_timings_csv(t, at_start, os);
  const std::string csv = os.str();
  EXPECT_EQ(csv.rfind("part,wall_s,segment_s\n", 0), 0u);
  EXPECT_NE(csv.find("\ndem,5,2\n"), std::string::npos);
  EXPECT_NE(csv.find("\ntotal,14,4\n"), std::string::npos);
  EXPECT_NE(csv.find("\ndem.pairs,1.5,0.5\n"), std::string::npos);
  EXPECT_NE(csv.find("\ncfd.pressure,0.25,0.25\n"), std::string::npos);
  EXPECT_NE(csv.find("\ndem_cfd_side_by_side,0,0\n"), std::string::npos);
}
