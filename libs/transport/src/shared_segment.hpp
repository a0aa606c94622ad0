#pragma once
// Same-host path for the large arrays of a message: a shared-memory segment per direction
// of a connection, the socket carrying only the header and where in the segment each array
// lies.
//
// Why: the state of 48,000 particles is 2-3 MB a message; through ZeroMQ's ipc transport it
// moves at ~2.5 GB/s (two kernel copies and 8 KB reads), which made the transport ~10 % of
// a coupling step of the 48k bubbling bed. A memcpy into and out of a shared page moves the
// same bytes ~10x faster.
//
// How it stays safe without locks or shared atomics:
//  - The sender's segment is an anonymous memfd. Its descriptor (pid, fd number, a random
//    64-bit token, size) travels in every manifest; the receiver opens /proc/PID/fd/FD, maps
//    it read-only and checks the token written at the segment's head. A receiver on another
//    host, in another PID namespace or without access fails that check and simply never
//    acknowledges the segment.
//  - Every manifest also acknowledges the peer's segment: the token this side mapped and the
//    sequence number of the last message whose arrays it has copied out. A sender writes
//    into its segment only when the peer has acknowledged the segment's token and every
//    message written into it; otherwise the arrays travel as frames, as before. So a segment
//    is never overwritten while its reader may still be reading, and a peer that cannot map
//    it costs nothing but the fallback.
//  - A segment cannot be pulled away: it is sealed at its size (F_SEAL_SHRINK, F_SEAL_GROW,
//    F_SEAL_SEAL) before it is offered, and a receiver maps only a segment sealed so. A
//    hostile peer can still write nonsense into it, which the receiver's checks (sizes,
//    finiteness, the protocol) refuse like any other bad message, but it cannot make a
//    read of the mapping fault.
//  - Nothing is left behind: the memfd has no name; it is freed when the last process that
//    maps it ends, however it ends.

#include <cstddef>
#include <cstdint>
#include <string>

namespace wurster::transport::detail {

/// Bytes before the data area of a segment: magic and token (the first cache line), then
/// the mailbox (kMailbox...).
inline constexpr std::size_t kSegmentHeader = 65536;

/// The mailbox in a segment's header: the header and manifest frames of one message, so
/// that on one host a message whose arrays are in the segment needs no socket at all.
/// At kMailboxSeq the message's sequence number (published last, with release order), then
/// the two frames' lengths, then their bytes from kMailboxData.
inline constexpr std::size_t kMailboxSeq = 64;
inline constexpr std::size_t kMailboxData = 128;
inline constexpr std::size_t kMailboxCapacity = kSegmentHeader - kMailboxData;

/// A sender's segment as a manifest describes it (all zero: none offered).
struct SegmentRef {
  std::uint32_t pid = 0;
  std::int32_t fd = -1;
  std::uint64_t token = 0;
  std::uint64_t size = 0;  ///< bytes of the data area
};

/// The sending half of one direction: owns the segment, tracks the peer's acknowledgements.
class SegmentWriter {
 public:
  SegmentWriter() = default;
  ~SegmentWriter();
  SegmentWriter(const SegmentWriter&) = delete;
  SegmentWriter& operator=(const SegmentWriter&) = delete;

  /// Data area of at least `bytes` that may be written now, or nullptr (the arrays then go
  /// as frames): the peer has not acknowledged the segment or some message in it yet, or the
  /// segment had to be replaced by a larger one (which the peer must acknowledge first).
  std::byte* reserve(std::size_t bytes);
  /// The segment's first byte (nullptr before the first segment), for its mailbox.
  [[nodiscard]] std::byte* base() const { return map_; }
  /// The peer has mapped the current segment.
  [[nodiscard]] bool peer_maps() const { return map_ != nullptr && peer_maps_; }
  /// Bytes of the current data area (0 before the first segment).
  [[nodiscard]] std::size_t capacity() const {
    return map_ == nullptr ? 0 : map_bytes_ - kSegmentHeader;
  }
  /// Sequence number of the message whose arrays were just written into reserve()'s area.
  std::uint64_t commit();
  /// The segment to offer in a manifest (zeros before the first reserve()).
  [[nodiscard]] SegmentRef ref() const;
  /// The peer's acknowledgement from one of its manifests.
  void acknowledge(std::uint64_t token, std::uint64_t seq);

 private:
  void release();
  int fd_ = -1;
  std::byte* map_ = nullptr;
  std::size_t map_bytes_ = 0;
  std::uint64_t token_ = 0;
  std::uint64_t written_ = 0;  // sequence number of the last message written
  std::uint64_t acked_ = 0;    // last one the peer says it copied out
  bool peer_maps_ = false;     // the peer acknowledged token_
  bool unavailable_ = false;   // memfd_create or mmap failed here: frames only
};

/// The receiving half of one direction: the mapping of the peer's segment.
class SegmentReader {
 public:
  SegmentReader() = default;
  ~SegmentReader();
  SegmentReader(const SegmentReader&) = delete;
  SegmentReader& operator=(const SegmentReader&) = delete;

  /// Looks at the peer's offered segment: maps it if it is new and readable here. Returns
  /// the data area, or nullptr if it cannot be read from this process.
  const std::byte* attach(const SegmentRef& ref);
  /// Bytes of the mapped data area (0 when none).
  [[nodiscard]] std::size_t size() const { return data_bytes_; }
  /// The mapped segment's first byte (nullptr when none), for its mailbox, and its owner.
  [[nodiscard]] const std::byte* base() const { return map_; }
  [[nodiscard]] std::uint32_t pid() const { return pid_; }
  /// Records that the arrays of message `seq` were copied out.
  void consumed(std::uint64_t seq) { consumed_ = seq; }
  /// What to acknowledge to the peer: the token mapped (0: none) and the last seq consumed.
  [[nodiscard]] std::uint64_t ack_token() const { return token_; }
  [[nodiscard]] std::uint64_t ack_seq() const { return consumed_; }

 private:
  void release();
  const std::byte* map_ = nullptr;
  std::size_t map_bytes_ = 0;
  std::size_t data_bytes_ = 0;
  std::uint64_t token_ = 0;
  std::uint64_t consumed_ = 0;
  std::uint64_t refused_token_ = 0;  // a segment that failed to map: not retried
  std::uint32_t pid_ = 0;
};

/// Both directions of one connection, and what travelled which way.
struct SharedLink {
  SharedLink() = default;
  ~SharedLink();
  SharedLink(const SharedLink&) = delete;
  SharedLink& operator=(const SharedLink&) = delete;

  bool enabled = true;  ///< false: offer no segment and map none (frames only)
  /// Largest array a message of the peer may declare, in bytes (0: the protocol's limit);
  /// checked before anything is allocated for it (ChannelOptions::max_frame_bytes).
  std::uint64_t max_array_bytes = 0;
  SegmentWriter out;
  SegmentReader in;
  std::uint64_t bytes_shared = 0;     ///< array bytes sent through the segment
  std::uint64_t bytes_framed = 0;     ///< array bytes sent as frames
  std::uint64_t messages_mailed = 0;  ///< messages sent through the segment's mailbox
  std::uint64_t messages_socket = 0;  ///< messages sent through the socket

  // Messages are numbered per direction (in every manifest) so that the two paths keep
  // their order: a sender uses the mailbox only when the peer has acknowledged receiving
  // every earlier message (none is in flight on the socket then).
  std::uint64_t sent = 0;       ///< number of the last message sent
  std::uint64_t acked = 0;      ///< the peer's acknowledgement: last of ours it received
  std::uint64_t to_ack = 0;     ///< last of the peer's received here (set before encode)
  std::uint64_t mail_seen = 0;  ///< number of the last message read from the peer's mailbox

  // The doorbells: this side's wake-up pipe (offered in the manifests; writing it wakes
  // this side's application thread) and the peer's, opened through /proc once the peer's
  // segment (the same pid) proved readable.
  std::uint32_t own_pid = 0;
  int own_doorbell = -1;
  int peer_doorbell = -1;
  std::uint32_t peer_doorbell_pid = 0;
  std::int32_t peer_doorbell_fd = -1;

  /// Opens the peer's doorbell (pid, fd) if offered, new, and of the process whose segment
  /// this side has mapped; false if there is none to ring.
  bool open_peer_doorbell(std::uint32_t pid, std::int32_t fd);
  /// The next message may go through the mailbox (the caller still checks that all its
  /// arrays went into the segment and that its frames fit).
  [[nodiscard]] bool mailbox_usable() const {
    return enabled && peer_doorbell >= 0 && out.peer_maps() && acked == sent;
  }
};

}  // namespace wurster::transport::detail
