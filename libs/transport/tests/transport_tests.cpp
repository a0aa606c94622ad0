// Channels: round trips over tcp, ipc and in-process; liveness through heartbeats; refusal
// of invalid messages. Waits use deadlines on conditions, never bare sleeps, except where
// a test must keep the application thread idle on purpose (heartbeats run regardless).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <thread>
#include <zmq.hpp>

#include "wurster/messages/protocol.hpp"
#include "wurster/transport/channel.hpp"
#include "wurster/transport/keys.hpp"

namespace wt = wurster::transport;
namespace v1 = wurster::v1;
using namespace std::chrono_literals;

namespace {

wt::ChannelOptions opts(v1::Role role, const std::string& name, double timeout = 1.0) {
  wt::ChannelOptions o;
  o.role = role;
  o.name = name;
  o.heartbeat_interval_s = 0.05;
  o.heartbeat_timeout_s = timeout;
  o.connect_timeout_s = 2.0;
  o.insecure_tcp = true;  // these tests are of the plain channel; Security.* the keyed one
  return o;
}

v1::Envelope hello() {
  v1::Envelope env;
  env.mutable_hello()->set_role(v1::ROLE_DEM);
  return env;
}

v1::Envelope state(std::uint32_t n) {
  v1::Envelope env;
  auto* s = env.mutable_particle_state();
  s->set_count(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    s->add_id(i);
    s->add_diameter(1e-3);
    s->add_density(1500);
    for (int d = 0; d < 3; ++d) {
      s->add_position(0.1 * i + d);
      s->add_velocity(-1.0 * d);
    }
  }
  return env;
}

// The socket file of an ipc endpoint of this test process, and the endpoint.
std::string ipc_path(const std::string& tag) {
  return "/tmp/wurster-test-" + tag + "-" + std::to_string(getpid()) + ".sock";
}
std::string ipc(const std::string& tag) { return "ipc://" + ipc_path(tag); }

// A hub and a node connected on `endpoint`, the node's hello received by the hub.
struct Connected {
  std::unique_ptr<wt::HubChannel> hub;
  std::unique_ptr<wt::NodeChannel> node;
  std::string peer;  ///< the node as the hub addresses it
};

Connected connected(const std::string& endpoint,
                    const wt::ChannelOptions& hub_options = opts(v1::ROLE_COUPLER, "coupler"),
                    const wt::ChannelOptions& node_options = opts(v1::ROLE_DEM, "dem-node")) {
  Connected c;
  c.hub = wt::bind_hub(endpoint, hub_options);
  c.node = wt::connect_node(c.hub->endpoint(), node_options);
  c.node->send(hello());
  auto in = c.hub->recv(3000ms);
  if (!in.has_value()) {
    throw std::runtime_error("the hub got no hello from the node within 3 s");
  }
  c.peer = in->peer;
  return c;
}

// Receives on the hub until a message arrives or the deadline passes.
std::optional<wt::Incoming> hub_recv(wt::HubChannel& hub, std::chrono::milliseconds within) {
  return hub.recv(within);
}

void round_trip(const std::string& endpoint) {
  auto hub = wt::bind_hub(endpoint, opts(v1::ROLE_COUPLER, "coupler"));
  auto node = wt::connect_node(hub->endpoint(), opts(v1::ROLE_DEM, "dem-node"));
  node->send(hello());
  auto in = hub_recv(*hub, 3000ms);
  ASSERT_TRUE(in.has_value());
  EXPECT_EQ(in->env.sender_name(), "dem-node");
  EXPECT_EQ(in->env.protocol_version(), wurster::messages::kProtocolVersion);
  ASSERT_TRUE(in->env.has_hello());
  hub->send(in->peer, state(1000));
  auto back = node->recv(3000ms);
  ASSERT_TRUE(back.has_value());
  ASSERT_TRUE(back->has_particle_state());
  EXPECT_EQ(back->particle_state().count(), 1000U);
  EXPECT_DOUBLE_EQ(back->particle_state().position(3 * 999 + 2), 0.1 * 999 + 2);
  EXPECT_EQ(back->sender_name(), "coupler");
}

}  // namespace

TEST(Transport, RoundTripTcp) { round_trip("tcp://127.0.0.1:0"); }

TEST(Transport, RoundTripIpc) { round_trip(ipc("round-trip")); }

// The hub removes its ipc endpoint's socket file when it closes (ZeroMQ leaves it).
TEST(Transport, HubRemovesItsIpcSocketFile) {
  const std::string path = ipc_path("unlink");
  {
    auto p = connected("ipc://" + path);
    EXPECT_EQ(access(path.c_str(), F_OK), 0) << "bound, the file exists";
  }
  EXPECT_NE(access(path.c_str(), F_OK), 0) << "closed, the file is gone";
}

TEST(Transport, RecvTimesOutWithNothingToRead) {
  auto hub = wt::bind_hub("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler"));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(hub->recv(100ms).has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 90ms);
}

TEST(Transport, HeartbeatsKeepBusyPeersAlive) {
  auto p = connected("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler", 0.5),
                     opts(v1::ROLE_DEM, "dem-node", 0.5));
  auto& hub = p.hub;
  auto& node = p.node;
  // Neither application thread touches its channel for 3x the timeout: a busy solver.
  std::this_thread::sleep_for(1500ms);
  EXPECT_NO_THROW(EXPECT_FALSE(hub->recv(10ms).has_value()));
  EXPECT_NO_THROW(EXPECT_FALSE(node->recv(10ms).has_value()));
}

// The application thread receives on the socket itself: a reply waited for arrives at once,
// not at the liveness thread's next tick (10 s here). A message the liveness thread took
// off the socket while the application was busy is handed over at the next recv, without
// waiting for its timeout.
TEST(Transport, MessagesReachAWaitingReceiverWithoutWaitingForAHeartbeatTick) {
  auto slow = [](v1::Role role, const std::string& name) {
    auto o = opts(role, name, 60.0);
    o.heartbeat_interval_s = 10.0;
    return o;
  };
  const std::string endpoint = ipc("tick");
  auto p = connected(endpoint, slow(v1::ROLE_COUPLER, "coupler"), slow(v1::ROLE_DEM, "dem-node"));
  auto& hub = p.hub;
  auto& node = p.node;
  for (int k = 0; k < 20; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    std::thread reply([&] {
      std::this_thread::sleep_for(5ms);  // the hub is in recv when it comes
      node->send(hello());
    });
    auto got = hub->recv(5000ms);
    reply.join();
    ASSERT_TRUE(got.has_value());
    // 1 s: far above a message's milliseconds, far below the 10 s tick.
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 1000ms) << "message " << k;
  }
}

TEST(Transport, MessageDrainedByTheLivenessThreadIsHandedOverAtTheNextRecv) {
  auto p = connected("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler", 5.0),
                     opts(v1::ROLE_DEM, "dem-node", 5.0));
  auto& hub = p.hub;
  auto& node = p.node;
  hub->send(p.peer, state(1000));
  // The node's application is busy for several ticks (50 ms): its liveness thread drains.
  std::this_thread::sleep_for(300ms);
  const auto t0 = std::chrono::steady_clock::now();
  auto got = node->recv(5000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->particle_state().count(), 1000U);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1000ms);
  EXPECT_FALSE(node->recv(0ms).has_value());
}

TEST(Transport, HubReportsDeadNodeByNameAndStep) {
  auto hub = wt::bind_hub("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler", 0.5));
  auto node = wt::connect_node(hub->endpoint(), opts(v1::ROLE_DEM, "dem-node", 0.5));
  node->set_last_step(42);
  node->send(hello());
  ASSERT_TRUE(hub->recv(3000ms).has_value());
  std::this_thread::sleep_for(200ms);  // let a heartbeat carrying step 42 arrive
  node.reset();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    while (std::chrono::steady_clock::now() - t0 < 5s) {
      hub->recv(100ms);
    }
    FAIL() << "no PeerLost within 5 s";
  } catch (const wt::PeerLost& e) {
    EXPECT_EQ(e.peer_name(), "dem-node");
    EXPECT_EQ(e.last_step(), 42U);
    EXPECT_NE(std::string(e.what()).find("dem-node stopped responding"), std::string::npos)
        << e.what();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  }
}

TEST(Transport, NodeReportsDeadCoupler) {
  auto hub = wt::bind_hub("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler", 0.5));
  auto node = wt::connect_node(hub->endpoint(), opts(v1::ROLE_DEM, "dem-node", 0.5));
  node->send(hello());
  ASSERT_TRUE(hub->recv(3000ms).has_value());
  std::this_thread::sleep_for(100ms);
  hub.reset();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(
      {
        while (std::chrono::steady_clock::now() - t0 < 5s) {
          node->recv(100ms);
        }
      },
      wt::PeerLost);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

TEST(Transport, NodeGivesUpWhenNoCouplerAnswers) {
  auto o = opts(v1::ROLE_DEM, "dem-node", 0.5);
  o.connect_timeout_s = 0.5;
  auto node = wt::connect_node("tcp://127.0.0.1:1", o);
  try {
    for (int i = 0; i < 50; ++i) {
      node->recv(100ms);
    }
    FAIL() << "no PeerLost";
  } catch (const wt::PeerLost& e) {
    EXPECT_NE(std::string(e.what()).find("no coupler answered at tcp://127.0.0.1:1"),
              std::string::npos)
        << e.what();
  }
}

TEST(Transport, TruncatedArrayIsRefusedNamingField) {
  auto hub = wt::bind_hub("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler"));
  auto node = wt::connect_node(hub->endpoint(), opts(v1::ROLE_DEM, "dem-node"));
  auto bad = state(10);
  bad.mutable_particle_state()->mutable_position()->RemoveLast();
  node->send(bad);
  try {
    hub->recv(3000ms);
    FAIL() << "accepted a truncated array";
  } catch (const wurster::messages::ProtocolError& e) {
    EXPECT_EQ(e.field(), "particle_state.position");
    EXPECT_FALSE(hub->last_bad_peer().empty());
  }
}

// The receiver checks the arrays finite while it copies them in (frames and shared memory
// alike); a NaN or infinity is still refused naming the field and the value's index, in a
// message well past the first (the shared-memory path) as in the first (frames).
TEST(Transport, ValueThatIsNotFiniteIsRefusedNamingFieldAndIndex) {
  const std::string endpoint = ipc("nan");
  auto p = connected(endpoint);
  auto& hub = p.hub;
  auto& node = p.node;
  const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity()};
  for (int round = 0; round < 6; ++round) {
    // Round trips with good states first, so that later ones go through the segment.
    hub->send(p.peer, state(3000));
    ASSERT_TRUE(node->recv(3000ms).has_value());
    auto s = state(3000);
    if (round % 2 == 1) {
      const int at = 1000 * round + 7;
      s.mutable_particle_state()->set_velocity(at, bad[(round / 2) % 2]);
      node->send(s);
      try {
        hub->recv(3000ms);
        FAIL() << "accepted a value that is not finite (round " << round << ")";
      } catch (const wurster::messages::ProtocolError& e) {
        EXPECT_EQ(e.field(), "particle_state.velocity");
        EXPECT_NE(std::string(e.what()).find("value " + std::to_string(at) + " is not finite"),
                  std::string::npos)
            << e.what();
      }
    } else {
      node->send(s);
      auto ok = hub->recv(3000ms);
      ASSERT_TRUE(ok.has_value());
      EXPECT_EQ(ok->env.particle_state().count(), 3000U);
    }
  }
  EXPECT_GT(node->stats().bytes_shared, 0U);  // later rounds went through the segment
}

TEST(Transport, OtherProtocolVersionIsRefusedNamingBoth) {
  auto hub = wt::bind_hub("tcp://127.0.0.1:0", opts(v1::ROLE_COUPLER, "coupler"));
  auto o = opts(v1::ROLE_DEM, "dem-node");
  o.protocol_version = 7;
  auto node = wt::connect_node(hub->endpoint(), o);
  node->send(hello());
  try {
    hub->recv(3000ms);
    FAIL() << "accepted version 7";
  } catch (const wurster::messages::ProtocolError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("version 7"), std::string::npos) << what;
    EXPECT_NE(what.find("this build speaks version " +
                        std::to_string(wurster::messages::kProtocolVersion)),
              std::string::npos)
        << what;
  }
}

TEST(Transport, InprocBehavesLikeSockets) {
  auto net =
      wt::make_inproc_network(2, opts(v1::ROLE_COUPLER, "coupler"),
                              {opts(v1::ROLE_DEM, "dem-node"), opts(v1::ROLE_CFD, "cfd-node")});
  net.nodes[1]->send(hello());
  auto in = net.hub->recv(100ms);
  ASSERT_TRUE(in.has_value());
  EXPECT_EQ(in->env.sender_name(), "cfd-node");
  net.hub->send(in->peer, state(3));
  auto back = net.nodes[1]->recv(100ms);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->particle_state().count(), 3U);
  auto bad = state(2);
  bad.mutable_particle_state()->mutable_id()->Add(5);
  net.nodes[0]->send(bad);
  EXPECT_THROW(net.hub->recv(100ms), wurster::messages::ProtocolError);
  net.nodes[0]->set_last_step(9);
  net.nodes[0].reset();
  try {
    net.hub->recv(100ms);
    FAIL();
  } catch (const wt::PeerLost& e) {
    EXPECT_EQ(e.peer_name(), "dem-node");
    EXPECT_EQ(e.last_step(), 9U);
  }
}

// Raw array frames: what the wire carries for large arrays.
#include "frames.hpp"

namespace {

// decode must refuse `frames` with a ProtocolError naming `field` and saying `says`.
void expect_refused(std::vector<zmq::message_t>& frames, wt::detail::SharedLink* link,
                    const std::string& field, const std::string& says) {
  try {
    (void)wt::detail::decode(frames, 0, link);
    FAIL() << "accepted a message that should be refused (" << says << ")";
  } catch (const wurster::messages::ProtocolError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Frames, LargeArraysTravelAsRawFramesAndComeBackIntact) {
  auto env = state(1000);
  env.set_protocol_version(wurster::messages::kProtocolVersion);
  env.set_sender_role(v1::ROLE_DEM);
  const auto original = env;
  auto frames = wt::detail::encode(env);
  // header, manifest, then id, position, velocity, diameter, density
  ASSERT_EQ(frames.size(), 7U);
  EXPECT_LT(frames[0].size(), 100U);  // the header no longer carries the arrays
  const auto back = wt::detail::decode(frames, 0);
  EXPECT_EQ(back.SerializeAsString(), original.SerializeAsString());
}

TEST(Frames, SmallArraysStayInTheHeader) {
  auto frames = wt::detail::encode(state(10));
  EXPECT_EQ(frames.size(), 2U);
}

TEST(Frames, TruncatedRawFrameIsRefusedNamingField) {
  auto frames = wt::detail::encode(state(1000));
  // Frame 3 is the position array (3000 doubles); drop its last value.
  frames[3] = zmq::message_t(frames[3].data(), frames[3].size() - sizeof(double));
  expect_refused(frames, nullptr, "particle_state.position", "declared 3000 values");
}

TEST(Frames, MissingRawFrameIsRefused) {
  auto frames = wt::detail::encode(state(1000));
  frames.pop_back();
  EXPECT_THROW((void)wt::detail::decode(frames, 0), wurster::messages::ProtocolError);
}

namespace {

// Overwrites the 4 bytes at `at` of a frame.
void patch_i32(zmq::message_t& frame, std::size_t at, std::int32_t v) {
  std::string bytes(static_cast<const char*>(frame.data()), frame.size());
  std::memcpy(bytes.data() + at, &v, sizeof v);
  frame = zmq::message_t(bytes.data(), bytes.size());
}

}  // namespace

// Found by fuzz/fuzz_frames.cpp (use after free): a manifest whose entries lie in two members
// of the payload oneof. Manifest layout (frames.cpp): message number u64, entry count u32,
// then per entry depth u32, path i32 x depth, type u32, count u64, offset u64 (32 bytes at
// depth 2). Entry 1 (particle_state.position, [21, 3]) is made dem_advance.force ([20, 5]):
// setting dem_advance deleted the particle_state that entry 0 (id) was to be copied into.
TEST(Frames, RawArraysInTwoMembersOfTheOneofAreRefused) {
  auto frames = wt::detail::encode(state(1000));
  constexpr std::size_t kEntry1Path = 8 + 4 + 32 + 4;
  patch_i32(frames[1], kEntry1Path, 20);
  patch_i32(frames[1], kEntry1Path + 4, 5);
  expect_refused(frames, nullptr, "dem_advance.force", "another member of the oneof 'payload'");
}

// Found while fixing the above: a raw array for a field that the header already fills was
// appended after the header's values into room reserved for the raw array alone.
TEST(Frames, RawArrayForAFieldTheHeaderFillsIsRefused) {
  auto frames = wt::detail::encode(state(1000));
  v1::Envelope header;
  ASSERT_TRUE(header.ParseFromArray(frames[0].data(), static_cast<int>(frames[0].size())));
  header.mutable_particle_state()->add_position(1.0);
  const std::string bytes = header.SerializeAsString();
  frames[0] = zmq::message_t(bytes.data(), bytes.size());
  expect_refused(frames, nullptr, "particle_state.position", "already has values");
}

// ---- Same-host shared-memory path (shared_segment.hpp) --------------------------------

namespace {

v1::Envelope stamped_state(std::uint32_t n) {
  auto env = state(n);
  env.set_protocol_version(wurster::messages::kProtocolVersion);
  env.set_sender_role(v1::ROLE_DEM);
  return env;
}

// One direction a -> b, then an empty-array reply b -> a that carries b's acknowledgement.
v1::Envelope pass(wt::detail::SharedLink& a, wt::detail::SharedLink& b, v1::Envelope env,
                  std::size_t* frame_count = nullptr, bool reply = true) {
  auto frames = wt::detail::encode(std::move(env), &a);
  if (frame_count != nullptr) {
    *frame_count = frames.size();
  }
  auto got = wt::detail::decode(frames, 0, &b);
  if (reply) {
    auto back = wt::detail::encode(hello(), &b);
    (void)wt::detail::decode(back, 0, &a);
  }
  return got;
}

}  // namespace

TEST(SharedArrays, ArraysMoveToTheSegmentOnceThePeerAcknowledgedIt) {
  wt::detail::SharedLink a, b;
  const auto original = stamped_state(1000);
  std::size_t frames = 0;
  // First message: the segment is offered, not yet known to be readable: frames.
  auto got = pass(a, b, original, &frames);
  EXPECT_EQ(frames, 7U);
  EXPECT_EQ(got.SerializeAsString(), original.SerializeAsString());
  EXPECT_EQ(a.bytes_shared, 0U);
  // b acknowledged the segment in its reply: from now on only header and manifest travel.
  for (int k = 0; k < 3; ++k) {
    got = pass(a, b, original, &frames);
    EXPECT_EQ(frames, 2U) << "message " << k;
    EXPECT_EQ(got.SerializeAsString(), original.SerializeAsString()) << "message " << k;
  }
  // id, diameter, density: 1000 x 8 B; position, velocity: 3000 x 8 B (cache-line aligned).
  EXPECT_EQ(a.bytes_shared, 3U * (3U * 8000U + 2U * 24000U));
}

TEST(SharedArrays, SegmentIsNotReusedBeforeThePeerCopiedTheLastMessageOut) {
  wt::detail::SharedLink a, b;
  (void)pass(a, b, stamped_state(1000));  // offer + acknowledgement
  auto first = wt::detail::encode(stamped_state(1000), &a);
  EXPECT_EQ(first.size(), 2U);  // in the segment
  // No reply yet: b may still be reading, so the next message goes as frames, intact.
  auto second_env = stamped_state(1000);
  second_env.mutable_particle_state()->set_position(0, 42.0);
  auto second = wt::detail::encode(second_env, &a);
  EXPECT_EQ(second.size(), 7U);
  const auto got1 = wt::detail::decode(first, 0, &b);
  const auto got2 = wt::detail::decode(second, 0, &b);
  EXPECT_EQ(got1.particle_state().position(0), 0.0);
  EXPECT_EQ(got2.particle_state().position(0), 42.0);
}

TEST(SharedArrays, LargerMessageReplacesTheSegmentAfterANewAcknowledgement) {
  wt::detail::SharedLink a, b;
  (void)pass(a, b, stamped_state(1000));
  std::size_t frames = 0;
  (void)pass(a, b, stamped_state(1000), &frames);
  EXPECT_EQ(frames, 2U);
  const auto big = stamped_state(5000);
  auto got = pass(a, b, big, &frames);
  EXPECT_EQ(frames, 7U);  // a new segment, offered
  EXPECT_EQ(got.SerializeAsString(), big.SerializeAsString());
  got = pass(a, b, big, &frames);
  EXPECT_EQ(frames, 2U);
  EXPECT_EQ(got.SerializeAsString(), big.SerializeAsString());
}

TEST(SharedArrays, PeerWithoutSharedMemoryGetsFramesOnly) {
  wt::detail::SharedLink a, b;
  b.enabled = false;  // e.g. run.shared_memory: false on that side
  std::size_t frames = 0;
  for (int k = 0; k < 3; ++k) {
    const auto original = stamped_state(1000);
    const auto got = pass(a, b, original, &frames);
    EXPECT_EQ(frames, 7U);
    EXPECT_EQ(got.SerializeAsString(), original.SerializeAsString());
  }
  EXPECT_EQ(a.bytes_shared, 0U);
  EXPECT_GT(a.bytes_framed, 0U);
}

namespace {

// Byte position of the first manifest entry's offset (after the message number and the
// entry count; a depth-2 path: particle_state.id).
constexpr std::size_t kFirstOffsetAt = 8 + 4 + 4 + 2 * 4 + 4 + 8;

void patch_first_offset(std::vector<zmq::message_t>& frames, std::uint64_t offset) {
  std::string man(static_cast<const char*>(frames[1].data()), frames[1].size());
  std::memcpy(man.data() + kFirstOffsetAt, &offset, sizeof(offset));
  frames[1] = zmq::message_t(man.data(), man.size());
}

}  // namespace

TEST(SharedArrays, ArrayPastTheSegmentIsRefusedNamingTheField) {
  wt::detail::SharedLink a, b;
  (void)pass(a, b, stamped_state(1000));
  auto frames = wt::detail::encode(stamped_state(1000), &a);
  ASSERT_EQ(frames.size(), 2U);
  patch_first_offset(frames, std::uint64_t{1} << 40);
  expect_refused(frames, &b, "particle_state.id", "runs past the segment");
}

TEST(SharedArrays, ArrayInASegmentTheReceiverCannotReadIsRefused) {
  wt::detail::SharedLink a, b, stranger;
  (void)pass(a, b, stamped_state(1000));
  auto frames = wt::detail::encode(stamped_state(1000), &a);
  ASSERT_EQ(frames.size(), 2U);
  // A receiver that never mapped a's segment (here: sharing off) cannot take the message.
  stranger.enabled = false;
  expect_refused(frames, &stranger, "particle_state.id", "has not mapped");
}

TEST(SharedArrays, ForeignDescriptorIsNotMapped) {
  // A descriptor naming a process that does not exist here (another host): not mapped, and
  // nothing acknowledged, so its sender keeps to frames.
  wt::detail::SegmentReader r;
  wt::detail::SegmentRef ref;
  ref.pid = 0x7ffffff0;
  ref.fd = 3;
  ref.token = 12345;
  ref.size = 4096;
  EXPECT_EQ(r.attach(ref), nullptr);
  EXPECT_EQ(r.ack_token(), 0U);
  // The token of a segment that exists but under another token (reused fd): refused too.
  wt::detail::SegmentWriter w;
  (void)w.reserve(1000);  // creates the segment
  auto real = w.ref();
  ASSERT_NE(real.token, 0U);
  real.token ^= 1;
  EXPECT_EQ(r.attach(real), nullptr);
  EXPECT_EQ(r.ack_token(), 0U);
}

namespace {

void shared_round_trips(bool sharing, wt::TransportStats& hub_stats,
                        wt::TransportStats& node_stats) {
  const std::string ep = ipc("shm");
  auto ho = opts(v1::ROLE_COUPLER, "coupler");
  auto no = opts(v1::ROLE_DEM, "dem-node");
  ho.shared_memory = sharing;
  no.shared_memory = sharing;
  auto p = connected(ep, ho, no);
  auto& hub = p.hub;
  auto& node = p.node;
  for (std::uint32_t k = 0; k < 4; ++k) {
    auto env = state(2000);
    env.mutable_particle_state()->set_position(7, 1.0 + k);
    hub->send(p.peer, env);
    auto got = node->recv(3000ms);
    ASSERT_TRUE(got.has_value());
    ASSERT_EQ(got->particle_state().count(), 2000U);
    EXPECT_EQ(got->particle_state().position(7), 1.0 + k);
    EXPECT_DOUBLE_EQ(got->particle_state().position(3 * 1999 + 2), 0.1 * 1999 + 2);
    node->send(std::move(*got));  // echo
    auto back = hub->recv(3000ms);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->env.particle_state().position(7), 1.0 + k);
    EXPECT_EQ(back->env.particle_state().id(1999), 1999U);
  }
  hub_stats = hub->stats();
  node_stats = node->stats();
}

}  // namespace

TEST(SharedArrays, ChannelsOnOneHostUseTheSegment) {
  wt::TransportStats hub_stats, node_stats;
  shared_round_trips(true, hub_stats, node_stats);
  // 4 messages each way of 2000 particles (72 B each: id, position, velocity, diameter,
  // density); the first each way offers the segment and goes as frames, the others share it.
  EXPECT_EQ(hub_stats.bytes_framed, 2000U * 72U);
  EXPECT_EQ(node_stats.bytes_framed, 2000U * 72U);
  EXPECT_EQ(hub_stats.bytes_shared, 3U * 2000U * 72U);
  EXPECT_EQ(node_stats.bytes_shared, 3U * 2000U * 72U);
}

TEST(SharedArrays, ChannelsWithSharedMemoryOffUseFramesOnly) {
  wt::TransportStats hub_stats, node_stats;
  shared_round_trips(false, hub_stats, node_stats);
  EXPECT_EQ(hub_stats.bytes_shared, 0U);
  EXPECT_EQ(node_stats.bytes_shared, 0U);
  EXPECT_EQ(hub_stats.bytes_framed, 4U * 2000U * 72U);
  EXPECT_EQ(node_stats.bytes_framed, 4U * 2000U * 72U);
}

// ---- Arrays placed by their producer (place()): written where the peer reads them.
namespace {

// A DemAdvance of n particles whose forces are placed, with its ids in the envelope.
void send_placed_forces(wt::HubChannel& hub, const std::string& peer, std::uint32_t n, double tag) {
  v1::Envelope env;
  auto* a = env.mutable_dem_advance();
  a->set_dt_dem(1e-5);
  a->set_substeps(10);
  a->set_count(n);
  for (std::uint32_t i = 0; i < n; ++i) a->add_id(i);
  const auto f = hub.place(peer, "dem_advance.force", 3 * std::size_t{n});
  ASSERT_EQ(f.size(), 3U * n);
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = tag + 1e-3 * static_cast<double>(k);
  hub.send(peer, std::move(env));
}

void expect_forces(const v1::Envelope& got, std::uint32_t n, double tag) {
  ASSERT_TRUE(got.has_dem_advance());
  const auto& a = got.dem_advance();
  ASSERT_EQ(a.force_size(), static_cast<int>(3 * n));
  ASSERT_EQ(a.id_size(), static_cast<int>(n));
  for (std::uint32_t k = 0; k < 3 * n; ++k) {
    ASSERT_EQ(a.force(static_cast<int>(k)), tag + 1e-3 * static_cast<double>(k)) << k;
  }
  EXPECT_EQ(a.id(static_cast<int>(n - 1)), n - 1);
}

}  // namespace

// The first messages go as frames (the segment is not acknowledged yet): the placed values
// are copied into the field at send. Once the peer maps the segment, the placed array is in
// it and only the ids are copied there; every message arrives with the same values.
TEST(SharedArrays, PlacedArraysArriveIntactAndLieInTheSegmentOnceItIsMapped) {
  const std::string ep = ipc("place");
  auto p = connected(ep);
  auto& hub = p.hub;
  auto& node = p.node;
  const std::uint32_t n = 2000;
  std::uint64_t shared_before = 0;
  for (int k = 0; k < 5; ++k) {
    shared_before = hub->stats().bytes_shared;
    const auto framed_before = hub->stats().bytes_framed;
    send_placed_forces(*hub, p.peer, n, 10.0 * k);
    auto got = node->recv(3000ms);
    ASSERT_TRUE(got.has_value());
    expect_forces(*got, n, 10.0 * k);
    node->send(hello());  // the reply acknowledges the segment and the message
    ASSERT_TRUE(hub->recv(3000ms).has_value());
    if (k == 0) {
      EXPECT_EQ(hub->stats().bytes_framed - framed_before, 4U * 8U * n);  // ids + forces
    }
    if (k >= 2) {  // placed 3n doubles + the ids (64-byte aligned), all in the segment
      EXPECT_EQ(hub->stats().bytes_shared - shared_before, 3U * 8U * n + 8U * n);
      EXPECT_EQ(hub->stats().bytes_framed, framed_before);
    }
  }
}

// Placed for a message the next one is not: dropped, and the one after is unaffected. A
// field that is no repeated double is refused naming it; so is a placed field also filled.
TEST(SharedArrays, PlacementsAreCheckedAndDroppedWithAnotherMessage) {
  auto net = wt::make_inproc_network(1, opts(v1::ROLE_COUPLER, "coupler"),
                                     {opts(v1::ROLE_DEM, "dem-node")});
  auto& hub = *net.hub;
  auto& node = *net.nodes[0];
  node.send(hello());
  auto in = hub.recv(1000ms);
  ASSERT_TRUE(in.has_value());
  (void)hub.place(in->peer, "dem_advance.force", 30);
  hub.send(in->peer, hello());
  auto got = node.recv(1000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_TRUE(got->has_hello());
  EXPECT_FALSE(got->has_dem_advance());
  send_placed_forces(hub, in->peer, 10, 3.0);
  got = node.recv(1000ms);
  ASSERT_TRUE(got.has_value());
  expect_forces(*got, 10, 3.0);
  for (const char* bad : {"dem_advance.forces", "dem_advance.id", "dem_advance", "nothing.at.all",
                          "dem_advance.dt_dem.x"}) {
    try {
      (void)hub.place(in->peer, bad, 3);
      ADD_FAILURE() << "placed " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos)
          << e.what();
    }
  }
  v1::Envelope twice;
  twice.mutable_dem_advance()->add_force(1.0);
  (void)hub.place(in->peer, "dem_advance.force", 3);
  EXPECT_THROW(hub.send(in->peer, std::move(twice)), std::logic_error);
  // From a node: its state's position placed, through a real channel.
  auto& n2 = node;
  auto s = state(100);
  s.mutable_particle_state()->clear_position();
  const auto pos = n2.place("particle_state.position", 300);
  for (std::size_t k = 0; k < pos.size(); ++k) pos[k] = static_cast<double>(k);
  n2.send(std::move(s));
  auto back = hub.recv(1000ms);
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->env.particle_state().position_size(), 300);
  EXPECT_EQ(back->env.particle_state().position(299), 299.0);
}

// ---- The mailbox: on one host, a message whose arrays are in the segment travels with its
// header in the segment too, and the peer is woken through its eventfd (no socket).
namespace {

v1::Envelope numbered_state(std::uint32_t n, double tag) {
  auto env = state(n);
  env.mutable_particle_state()->set_position(0, tag);
  env.set_step(static_cast<std::uint64_t>(tag));
  return env;
}

}  // namespace

// Lockstep round trips move to the mailboxes once both sides mapped each other's segment;
// messages sent while the peer has not acknowledged the last go through the socket, and
// all arrive in the order sent, whichever way each came.
TEST(SharedArrays, MailboxCarriesLockstepMessagesAndOrderIsKeptAcrossBothPaths) {
  const std::string ep = ipc("mail");
  auto p = connected(ep);
  auto& hub = p.hub;
  auto& node = p.node;
  for (int k = 1; k <= 6; ++k) {
    hub->send(p.peer, numbered_state(500, k));
    auto got = node->recv(3000ms);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->particle_state().position(0), k);
    node->send(numbered_state(500, -k));
    auto back = hub->recv(3000ms);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->env.particle_state().position(0), -k);
  }
  const auto h = hub->stats(), n = node->stats();
  EXPECT_GE(h.messages_shared, 3U);  // the first ones offer and acknowledge the segments
  EXPECT_GE(n.messages_shared, 3U);
  // A burst: only the first may use the mailbox (the node has acknowledged nothing since).
  for (int k = 10; k < 16; ++k) {
    hub->send(p.peer, numbered_state(500, k));
  }
  const auto burst = hub->stats();
  EXPECT_LE(burst.messages_shared - h.messages_shared, 1U);
  EXPECT_GE(burst.messages_socket - h.messages_socket, 5U);
  for (int k = 10; k < 16; ++k) {
    auto got = node->recv(3000ms);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->step(), static_cast<std::uint64_t>(k)) << "out of order";
    EXPECT_EQ(got->particle_state().position(0), k);
  }
  // The node's reply acknowledges them all: lockstep is back on the mailbox.
  node->send(numbered_state(500, -1));
  ASSERT_TRUE(hub->recv(3000ms).has_value());
  hub->send(p.peer, numbered_state(500, 99));
  auto got = node->recv(3000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->step(), 99U);
  EXPECT_EQ(hub->stats().messages_shared, burst.messages_shared + 1);
}

TEST(SharedArrays, NoMailboxWithSharedMemoryOff) {
  wt::TransportStats hub_stats, node_stats;
  shared_round_trips(false, hub_stats, node_stats);
  EXPECT_EQ(hub_stats.messages_shared, 0U);
  EXPECT_EQ(node_stats.messages_shared, 0U);
  EXPECT_GE(hub_stats.messages_socket, 4U);
}

// ---------------------------------------------------------------------------------------
// Security: CURVE keys, the ZAP handler's role binding, refusals, the frame size cap, and
// a shared segment that a peer cannot pull away.

namespace {

// The hub's and a node's options with the keys of `keys` (files as `wurster keys` writes).
wt::ChannelOptions keyed(const wt::RunKeys& keys, v1::Role role, const std::string& name) {
  auto o = opts(role, name);
  o.insecure_tcp = false;
  o.security = wt::parse_key_file(wt::key_file_text(keys, role), name + ".key", role);
  return o;
}

}  // namespace

TEST(Security, TcpBindWithoutKeysIsRefusedNamingTheKey) {
  auto o = opts(v1::ROLE_COUPLER, "coupler");
  o.insecure_tcp = false;
  try {
    auto hub = wt::bind_hub("tcp://127.0.0.1:0", o);
    FAIL() << "bound tcp without keys";
  } catch (const wt::TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("run.insecure_tcp"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wurster keys"), std::string::npos) << e.what();
  }
  // ipc stays as it was: an owner-only socket file, no keys needed.
  EXPECT_NO_THROW(auto hub = wt::bind_hub(ipc("no-keys"), o));
}

TEST(Security, NodeWithTheRunsKeyConnectsBoundToItsRoleAndMessagesArriveIntact) {
  const auto keys = wt::generate_run_keys({v1::ROLE_DEM, v1::ROLE_CFD});
  auto p = connected("tcp://127.0.0.2:0", keyed(keys, v1::ROLE_COUPLER, "coupler"),
                     keyed(keys, v1::ROLE_DEM, "dem-node"));
  p.hub->send(p.peer, state(1000));
  auto got = p.node->recv(3000ms);
  ASSERT_TRUE(got.has_value());
  EXPECT_DOUBLE_EQ(got->particle_state().position(3 * 999 + 2), 0.1 * 999 + 2);
  p.node->send(std::move(*got));
  auto back = p.hub->recv(3000ms);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->key_role, v1::ROLE_DEM);  // from the ZAP handler, not from the message
  EXPECT_EQ(back->env.particle_state().id(999), 999U);
  EXPECT_EQ(p.hub->refusals().handshakes_failed, 0U);
}

TEST(Security, NodesWithoutTheRunsKeyAreRefusedInTheHandshakeAndCounted) {
  const auto keys = wt::generate_run_keys({v1::ROLE_DEM});
  auto hub = wt::bind_hub("tcp://127.0.0.2:0", keyed(keys, v1::ROLE_COUPLER, "coupler"));
  // No key at all; a key pair of its own that knows the coupler's public key; the key
  // file of another run.
  auto plain = opts(v1::ROLE_DEM, "plain");
  auto own = opts(v1::ROLE_DEM, "own-key");
  own.security.own = wt::generate_key_pair();
  own.security.coupler_key = keys.coupler.public_key;
  const auto other_run = wt::generate_run_keys({v1::ROLE_DEM});
  auto other = keyed(other_run, v1::ROLE_DEM, "other-run");
  std::vector<std::unique_ptr<wt::NodeChannel>> nodes;
  for (const auto& o : {plain, own, other}) {
    nodes.push_back(wt::connect_node(hub->endpoint(), o));
    nodes.back()->send(hello());
  }
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < deadline &&
         (hub->refusals().handshakes_failed < 3 || hub->refusals().keys_refused < 1)) {
    EXPECT_FALSE(hub->recv(50ms).has_value());  // nothing of theirs reaches the hub
  }
  EXPECT_GE(hub->refusals().handshakes_failed, 3U);
  EXPECT_GE(hub->refusals().keys_refused, 1U);  // the own key pair, refused by ZAP
  // The run's own node still connects.
  auto node = wt::connect_node(hub->endpoint(), keyed(keys, v1::ROLE_DEM, "dem-node"));
  node->send(hello());
  std::optional<wt::Incoming> in;
  for (int i = 0; i < 60 && !in; ++i) {
    in = hub->recv(50ms);
  }
  ASSERT_TRUE(in.has_value());
  EXPECT_EQ(in->env.sender_name(), "dem-node");
  EXPECT_EQ(in->key_role, v1::ROLE_DEM);
}

TEST(Security, NodeRefusedInTheHandshakeGivesUpNamingTheKey) {
  const auto keys = wt::generate_run_keys({v1::ROLE_DEM});
  auto hub = wt::bind_hub("tcp://127.0.0.2:0", keyed(keys, v1::ROLE_COUPLER, "coupler"));
  auto o = opts(v1::ROLE_DEM, "dem-node");
  o.connect_timeout_s = 0.5;
  auto node = wt::connect_node(hub->endpoint(), o);
  node->send(hello());
  try {
    for (int i = 0; i < 50; ++i) {
      node->recv(100ms);
      node->send(hello());  // must not block on a connection that never comes up
    }
    FAIL() << "no PeerLost";
  } catch (const wt::PeerLost& e) {
    EXPECT_NE(std::string(e.what()).find("--key FILE"), std::string::npos) << e.what();
  }
}

TEST(Security, OversizedFrameClosesItsConnectionBeforeItIsStored) {
  auto ho = opts(v1::ROLE_COUPLER, "coupler");
  ho.max_frame_bytes = 1 << 20;
  auto hub = wt::bind_hub("tcp://127.0.0.1:0", ho);
  zmq::context_t ctx;
  zmq::socket_t rogue(ctx, zmq::socket_type::dealer);
  rogue.set(zmq::sockopt::linger, 0);
  rogue.connect(hub->endpoint());
  std::string big(2 << 20, 'x');
  rogue.send(zmq::message_t(std::string("M")), zmq::send_flags::sndmore);
  rogue.send(zmq::message_t(big), zmq::send_flags::sndmore);
  rogue.send(zmq::message_t(std::string(60, '\0')), zmq::send_flags::none);
  // Before the cap, this arrived as a message and was refused (ProtocolError) by recv.
  for (int i = 0; i < 10; ++i) {
    EXPECT_NO_THROW(EXPECT_FALSE(hub->recv(50ms).has_value()));
  }
  auto node = wt::connect_node(hub->endpoint(), opts(v1::ROLE_DEM, "dem-node"));
  node->send(state(1000));  // 24 kB arrays: under the cap
  auto in = hub->recv(3000ms);
  ASSERT_TRUE(in.has_value());
  EXPECT_EQ(in->env.particle_state().count(), 1000U);
}

TEST(KeyFiles, RoundTripForEveryRoleAndEveryKeyCharacter) {
  // Z85 keys contain '#' and ':' (about one key in three has a '#'): 30 key sets.
  for (int k = 0; k < 30; ++k) {
    const auto keys = wt::generate_run_keys({v1::ROLE_DEM, v1::ROLE_CFD, v1::ROLE_DRYING});
    const auto c =
        wt::parse_key_file(wt::key_file_text(keys, v1::ROLE_COUPLER), "c", v1::ROLE_COUPLER);
    EXPECT_EQ(c.own.secret_key, keys.coupler.secret_key);
    ASSERT_EQ(c.nodes.size(), 3U);
    EXPECT_EQ(c.nodes.at(keys.nodes.at(v1::ROLE_CFD).public_key), v1::ROLE_CFD);
    const auto d = wt::parse_key_file(wt::key_file_text(keys, v1::ROLE_DEM), "d", v1::ROLE_DEM);
    EXPECT_EQ(d.own.public_key, keys.nodes.at(v1::ROLE_DEM).public_key);
    EXPECT_EQ(d.coupler_key, keys.coupler.public_key);
  }
}

TEST(KeyFiles, BadKeyFilesAreRefusedNamingWhatIsWrong) {
  const auto keys = wt::generate_run_keys({v1::ROLE_DEM, v1::ROLE_CFD});
  const std::string dem = wt::key_file_text(keys, v1::ROLE_DEM);
  auto refused = [](const std::string& text, v1::Role role, const std::string& want) {
    try {
      (void)wt::parse_key_file(text, "x.key", role);
      ADD_FAILURE() << "accepted; wanted an error with '" << want << "'";
    } catch (const wt::KeyError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  refused(dem, v1::ROLE_CFD, "this process is cfd-node");
  refused(dem, v1::ROLE_COUPLER, "this process is coupler");
  std::string wrong_public = dem;
  const auto at = wrong_public.find("public: ") + 8;
  wrong_public.replace(at, 40, keys.nodes.at(v1::ROLE_CFD).public_key);
  refused(wrong_public, v1::ROLE_DEM, "not the public key of 'secret:'");
  refused("role: dem-node\npublic: short\n", v1::ROLE_DEM, "x.key:2: public: expected a CURVE key");
  refused(dem + "colour: blue\n", v1::ROLE_DEM, "unknown entry 'colour'");
  refused(
      wt::key_file_text(keys, v1::ROLE_COUPLER) + "node coupler: " + keys.coupler.public_key + "\n",
      v1::ROLE_COUPLER, "is no node role");
}

TEST(KeyFiles, FilesAreWrittenOwnerOnlyAndAReadableOneIsRefused) {
  const std::string path = "/tmp/wurster-test-key-" + std::to_string(getpid());
  ::unlink(path.c_str());
  const auto keys = wt::generate_run_keys({v1::ROLE_DEM});
  wt::write_key_file(path, wt::key_file_text(keys, v1::ROLE_DEM));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  EXPECT_EQ(wt::read_key_file(path, v1::ROLE_DEM).own.public_key,
            keys.nodes.at(v1::ROLE_DEM).public_key);
  EXPECT_THROW(wt::write_key_file(path, "x"), wt::KeyError);  // never replaced
  ::chmod(path.c_str(), 0644);
  try {
    (void)wt::read_key_file(path, v1::ROLE_DEM);
    ADD_FAILURE() << "a group-readable key file was accepted";
  } catch (const wt::KeyError& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
  ::unlink(path.c_str());
  // Through a descriptor, as the launcher hands it over.
  const int fd = wt::key_fd(wt::key_file_text(keys, v1::ROLE_DEM));
  EXPECT_EQ(wt::read_key_fd(fd, v1::ROLE_DEM).coupler_key, keys.coupler.public_key);
}

TEST(SharedArrays, SegmentIsSealedSoThatNoPeerCanTruncateIt) {
  wt::detail::SegmentWriter w;
  (void)w.reserve(100000);
  const auto ref = w.ref();
  ASSERT_NE(ref.token, 0U);
  // What a peer with the descriptor (opened through /proc, as a reader does) can try.
  const std::string path = "/proc/self/fd/" + std::to_string(ref.fd);
  const int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  EXPECT_NE(::ftruncate(fd, 4096), 0);
  EXPECT_EQ(errno, EPERM);
  EXPECT_NE(::ftruncate(fd, 0), 0);
  struct stat st {};
  ASSERT_EQ(::fstat(fd, &st), 0);
  EXPECT_GE(static_cast<std::uint64_t>(st.st_size), wt::detail::kSegmentHeader + ref.size);
  ::close(fd);
}

TEST(SharedArrays, UnsealedSegmentIsNotMapped) {
  // A peer offers a segment it can still truncate: a mapping of it would die of SIGBUS
  // once the peer shrinks it, so the reader refuses it (and keeps to frames).
  const std::size_t size = 4096;
  const std::size_t total = wt::detail::kSegmentHeader + size;
  const int fd = memfd_create("rogue", MFD_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(total)), 0);
  // The head a real segment has: magic "WURSTSHM" (shared_segment.cpp) and the token.
  const std::uint64_t magic = 0x4d48535453525557ULL, token = 777;
  ASSERT_EQ(::pwrite(fd, &magic, 8, 0), 8);
  ASSERT_EQ(::pwrite(fd, &token, 8, 8), 8);
  wt::detail::SegmentReader r;
  wt::detail::SegmentRef ref;
  ref.pid = static_cast<std::uint32_t>(getpid());
  ref.fd = fd;
  ref.token = token;
  ref.size = size;
  EXPECT_EQ(r.attach(ref), nullptr);
  EXPECT_EQ(r.ack_token(), 0U);
  // Sealed the same file would be taken: the refusal is the seal's, nothing else.
  const int sealed = memfd_create("sealed", MFD_CLOEXEC | MFD_ALLOW_SEALING);
  ASSERT_GE(sealed, 0);
  ASSERT_EQ(::ftruncate(sealed, static_cast<off_t>(total)), 0);
  ASSERT_EQ(::pwrite(sealed, &magic, 8, 0), 8);
  ASSERT_EQ(::pwrite(sealed, &token, 8, 8), 8);
  ASSERT_EQ(fcntl(sealed, F_ADD_SEALS, F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_SEAL), 0);
  ref.fd = sealed;
  ref.token = token;
  wt::detail::SegmentReader r2;
  EXPECT_NE(r2.attach(ref), nullptr);
  ::close(fd);
  ::close(sealed);
}

TEST(SharedArrays, DeclaredArrayOverTheCapIsRefusedBeforeAllocation) {
  // The manifest declares the counts; a receiver with a cap refuses a larger array before
  // it reserves room for it (a segment can hold more than a socket frame may).
  wt::detail::SharedLink a, b;
  b.max_array_bytes = 10000;
  auto frames = wt::detail::encode(stamped_state(1000), &a);  // ids 8 kB, positions 24 kB
  expect_refused(frames, &b, "particle_state.position", "more than the 10000 bytes");
  wt::detail::SharedLink c;
  c.max_array_bytes = 24000;  // exactly the largest array: taken
  auto again = wt::detail::encode(stamped_state(1000), &a);
  EXPECT_EQ(wt::detail::decode(again, 0, &c).particle_state().count(), 1000U);
}
