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

#include <span>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "shared_segment.hpp"
#include "wurster/v1/wurster.pb.h"

namespace wurster::transport::detail {

/// Arrays shorter than this stay inside the protobuf header.
inline constexpr int kRawThreshold = 256;

/// An array of the next message, written in place by its producer (channel place()).
struct Placed {
  std::vector<std::int32_t> path;  ///< field numbers from the envelope down
  std::uint64_t count = 0;
  bool in_segment = false;  ///< at `offset` in the sender's segment; else in `heap`
  std::uint64_t offset = 0;
  std::vector<double> heap;
};

/// The arrays placed for the next message on one link.
struct Placements {
  std::vector<Placed> pending;
  std::size_t segment_end = 0;  ///< bytes of the segment the placed arrays take
};

/// Room for `count` values of the repeated double field `field` (dotted path from the
/// envelope, e.g. "dem_advance.force") in the next message: in `link`'s segment when the
/// peer can read it there now (then the message's other arrays follow it), else in memory
/// of `p`'s own. Throws std::invalid_argument if `field` is no repeated double field.
[[nodiscard]] std::span<double> place(Placements& p, SharedLink* link, const std::string& field,
                                      std::size_t count);

/// Puts the placed arrays kept in memory into their fields of `env` (copied), drops those
/// whose message `env` is not, and returns the ones in the segment (for the manifest).
/// Clears `p`. Throws std::logic_error if a placed field is also filled in `env`.
std::vector<Placed> attach_placed(v1::Envelope& env, Placements& p);

/// Frames [header][manifest][raw array]... of an envelope (consumed: arrays are moved out).
/// With `link`, the arrays are written into its segment when the peer can take them there;
/// with `placed`, the arrays placed for this message come along (see place()).
[[nodiscard]] std::vector<zmq::message_t> encode(v1::Envelope env, SharedLink* link = nullptr,
                                                 Placements* placed = nullptr);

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

/// The sender's number of a message (per direction, from 1), from its manifest frame; 0 if
/// the frame is too short to hold one.
[[nodiscard]] std::uint64_t message_number(const zmq::message_t& manifest);

}  // namespace wurster::transport::detail
