#pragma once
// Encoding of an envelope into ZeroMQ frames: the protobuf header plus large numeric arrays
// as raw little-endian frames.
//
// protobuf serialises and parses packed repeated doubles element by element; for the state
// of 1e5 particles that costs tens of milliseconds per message, against well under one for
// a memcpy. So every repeated double/uint64 field with at least kRawThreshold values,
// anywhere in the envelope, travels as its own frame, and the header carries a manifest of
// them (field path and count). The receiver puts the arrays back where they were and checks
// each frame's size against its declared count before anything else sees the message.
// With a SharedLink (same host, shared_segment.hpp) the arrays go through the sender's
// shared-memory segment instead of frames whenever the peer has shown it can read it.

#include <zmq.hpp>

#include <vector>

#include "shared_segment.hpp"
#include "wurster/v1/wurster.pb.h"

namespace wurster::transport::detail {

/// Arrays shorter than this stay inside the protobuf header.
inline constexpr int kRawThreshold = 256;

/// Frames [header][manifest][raw array]... of an envelope (consumed: arrays are moved out).
/// With `link`, the arrays are written into its segment when the peer can take them there.
[[nodiscard]] std::vector<zmq::message_t> encode(v1::Envelope env, SharedLink* link = nullptr);

/// Rebuilds an envelope from frames[first..]; throws messages::ProtocolError naming the
/// field if the header does not parse, the manifest is malformed, or a raw frame's size does
/// not match its declared count, or an array said to be in the peer's shared segment cannot
/// be read from it. With `link`, takes the peer's acknowledgement and offered segment.
/// Does not validate the payload itself.
/// `finite`, if given, receives the data pointers of the arrays checked finite while they
/// were copied in (for messages::validate, which then does not scan them again).
[[nodiscard]] v1::Envelope decode(std::vector<zmq::message_t>& frames, std::size_t first,
                                  SharedLink* link = nullptr,
                                  std::vector<const double*>* finite = nullptr);

}  // namespace wurster::transport::detail
