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

#include <zmq.hpp>

#include <vector>

#include "wurster/v1/wurster.pb.h"

namespace wurster::transport::detail {

/// Arrays shorter than this stay inside the protobuf header.
inline constexpr int kRawThreshold = 256;

/// Frames [header][manifest][raw array]... of an envelope (consumed: arrays are moved out).
[[nodiscard]] std::vector<zmq::message_t> encode(v1::Envelope env);

/// Rebuilds an envelope from frames[first..]; throws messages::ProtocolError naming the
/// field if the header does not parse, the manifest is malformed, or a raw frame's size does
/// not match its declared count. Does not validate the payload itself.
[[nodiscard]] v1::Envelope decode(std::vector<zmq::message_t>& frames, std::size_t first);

}  // namespace wurster::transport::detail
