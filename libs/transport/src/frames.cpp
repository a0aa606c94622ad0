#include "frames.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "wurster/messages/protocol.hpp"

// The aggregate RepeatedField accessors of protobuf's reflection are marked deprecated in
// favour of RepeatedFieldRef, which has no contiguous data() access; bulk memcpy is the
// whole point here, so the deprecated (still supported in 3.21) accessors are used.
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"

namespace wurster::transport::detail {

static_assert(std::endian::native == std::endian::little,
              "raw array frames are little-endian; add byte swapping for this platform");

namespace gp = google::protobuf;

namespace {

enum ElementType : std::uint32_t { kDouble = 1, kUint64 = 2 };

struct Entry {
  std::vector<std::int32_t> path;  // field numbers from the envelope down to the array
  ElementType type;
  std::uint64_t count;
  std::uint64_t offset;  // in the sender's shared segment, or kInFrame
};

// Entry::offset of an array that travels as its own frame.
constexpr std::uint64_t kInFrame = ~std::uint64_t{0};

// A large array found in the envelope, still in place.
struct Found {
  Entry entry;
  gp::Message* msg;
  const gp::FieldDescriptor* field;
  const void* data;
  std::size_t bytes;
};

void put(std::string& out, const void* p, std::size_t n) {
  out.append(static_cast<const char*>(p), n);
}

template <typename T>
void put(std::string& out, const T& v) {
  put(out, &v, sizeof(T));
}

template <typename T>
T take(const char*& p, const char* end, const char* what) {
  if (static_cast<std::size_t>(end - p) < sizeof(T)) {
    throw messages::ProtocolError("envelope.raw_manifest", std::string("truncated at ") + what);
  }
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

// Lists the large arrays of `msg` and of its set sub-messages.
void find_arrays(gp::Message& msg, std::vector<std::int32_t>& path, std::vector<Found>& found) {
  const gp::Descriptor* d = msg.GetDescriptor();
  const gp::Reflection* r = msg.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const gp::FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) {
      const int n = r->FieldSize(msg, f);
      if (n < kRawThreshold) {
        continue;
      }
      path.push_back(f->number());
      const auto count = static_cast<std::uint64_t>(n);
      if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_DOUBLE) {
        found.push_back({{path, kDouble, count, kInFrame},
                         &msg,
                         f,
                         r->GetRepeatedField<double>(msg, f).data(),
                         sizeof(double) * count});
      } else if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_UINT64) {
        found.push_back({{path, kUint64, count, kInFrame},
                         &msg,
                         f,
                         r->GetRepeatedField<std::uint64_t>(msg, f).data(),
                         sizeof(std::uint64_t) * count});
      }
      path.pop_back();
    } else if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_MESSAGE && r->HasField(msg, f)) {
      path.push_back(f->number());
      find_arrays(*r->MutableMessage(&msg, f), path, found);
      path.pop_back();
    }
  }
}

// Arrays start on cache lines in the segment.
std::size_t aligned(std::size_t bytes) { return (bytes + 63) / 64 * 64; }

}  // namespace

namespace {

// The field a placed path names in `env` (its parent messages created on the way).
gp::RepeatedField<double>* placed_field(gp::Message& env, const std::vector<std::int32_t>& path) {
  gp::Message* msg = &env;
  for (std::size_t level = 0; level + 1 < path.size(); ++level) {
    const gp::FieldDescriptor* f = msg->GetDescriptor()->FindFieldByNumber(path[level]);
    msg = msg->GetReflection()->MutableMessage(msg, f);
  }
  const gp::FieldDescriptor* f = msg->GetDescriptor()->FindFieldByNumber(path.back());
  return msg->GetReflection()->MutableRepeatedField<double>(msg, f);
}

}  // namespace

std::span<double> place(Placements& p, SharedLink* link, const std::string& field,
                        std::size_t count) {
  Placed entry;
  const gp::Descriptor* d = v1::Envelope::descriptor();
  const gp::FieldDescriptor* f = nullptr;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = field.find('.', from);
    const std::string name = field.substr(from, dot == std::string::npos ? dot : dot - from);
    f = d == nullptr ? nullptr : d->FindFieldByName(name);
    if (f == nullptr) {
      throw std::invalid_argument("place: '" + field + "' names no field of wurster.v1.Envelope");
    }
    entry.path.push_back(f->number());
    if (dot == std::string::npos) {
      break;
    }
    if (f->is_repeated() || f->cpp_type() != gp::FieldDescriptor::CPPTYPE_MESSAGE) {
      throw std::invalid_argument("place: '" + field + "': " + name + " is not a sub-message");
    }
    d = f->message_type();
    from = dot + 1;
  }
  if (!f->is_repeated() || f->cpp_type() != gp::FieldDescriptor::CPPTYPE_DOUBLE) {
    throw std::invalid_argument("place: '" + field + "' is not a repeated double field");
  }
  entry.count = count;
  const std::size_t bytes = count * sizeof(double);
  std::byte* area = nullptr;
  if (link != nullptr && link->enabled && bytes > 0) {
    const std::size_t end = p.segment_end + bytes;
    // With arrays placed in it already the segment must not be replaced (reserve() would
    // unmap them): only what fits it now goes there.
    if (p.segment_end == 0 || end <= link->out.capacity()) {
      area = link->out.reserve(end);
    }
  }
  if (area != nullptr) {
    entry.in_segment = true;
    entry.offset = p.segment_end;
    p.segment_end += aligned(bytes);
    p.pending.push_back(std::move(entry));
    return {reinterpret_cast<double*>(area + p.pending.back().offset), count};
  }
  entry.heap.resize(count);
  p.pending.push_back(std::move(entry));
  return p.pending.back().heap;
}

std::vector<Placed> attach_placed(v1::Envelope& env, Placements& p) {
  std::vector<Placed> in_segment;
  for (auto& pl : p.pending) {
    const gp::FieldDescriptor* top = env.GetDescriptor()->FindFieldByNumber(pl.path.front());
    if (pl.path.size() > 1 && !env.GetReflection()->HasField(env, top)) {
      continue;  // placed for a message this is not
    }
    auto* rf = placed_field(env, pl.path);
    if (!rf->empty()) {
      throw std::logic_error("a placed array's field is also filled in the envelope");
    }
    if (pl.in_segment) {
      in_segment.push_back(std::move(pl));
    } else {
      rf->Reserve(static_cast<int>(pl.count));
      std::memcpy(rf->AddNAlreadyReserved(static_cast<int>(pl.count)), pl.heap.data(),
                  pl.count * sizeof(double));
    }
  }
  p.pending.clear();
  p.segment_end = 0;
  return in_segment;
}

std::vector<zmq::message_t> encode(v1::Envelope env, SharedLink* link, Placements* placed) {
  const bool sharing = link != nullptr && link->enabled;
  std::vector<Placed> in_place;
  std::size_t start = 0;  // the placed arrays' bytes at the head of the segment
  if (placed != nullptr) {
    start = placed->segment_end;
    in_place = attach_placed(env, *placed);
  }
  std::vector<Found> found;
  std::vector<std::int32_t> path;
  find_arrays(env, path, found);
  std::size_t total = 0;
  for (const auto& a : found) {
    total += aligned(a.bytes);
  }
  std::byte* area = nullptr;
  if (sharing && total > 0) {
    if (in_place.empty()) {
      area = link->out.reserve(total);
    } else if (start + total <= link->out.capacity()) {
      area = link->out.reserve(start + total);  // free since place(): the same area
    }
  }
  // The placed arrays in the segment take its head (placements dropped with another
  // message took none of this one's).
  const std::size_t head = in_place.empty() ? 0 : start;
  std::uint64_t seq = 0;
  std::vector<zmq::message_t> raws;
  if (area != nullptr) {
    std::size_t at = head;
    for (auto& a : found) {
      std::memcpy(area + at, a.data, a.bytes);
      a.entry.offset = at;
      at += aligned(a.bytes);
    }
  }
  if (area != nullptr || !in_place.empty()) {
    seq = link->out.commit();
    link->bytes_shared += head + (area != nullptr ? total : 0);
  }
  if (area == nullptr) {  // the arrays not placed go as frames
    raws.reserve(found.size());
    for (const auto& a : found) {
      raws.emplace_back(a.data, a.bytes);
    }
    if (link != nullptr) {
      link->bytes_framed += total;
    }
  }
  for (const auto& a : found) {
    a.msg->GetReflection()->ClearField(a.msg, a.field);
  }
  std::string manifest;
  put(manifest, link != nullptr ? ++link->sent : std::uint64_t{0});  // this message's number
  put(manifest, static_cast<std::uint32_t>(found.size() + in_place.size()));
  auto put_entry = [&](const Entry& e) {
    put(manifest, static_cast<std::uint32_t>(e.path.size()));
    put(manifest, e.path.data(), sizeof(std::int32_t) * e.path.size());
    put(manifest, e.type);
    put(manifest, e.count);
    put(manifest, e.offset);
  };
  for (const auto& pl : in_place) {
    put_entry({pl.path, kDouble, pl.count, pl.offset});
  }
  for (const auto& a : found) {
    put_entry(a.entry);
  }
  // The sender's segment on offer, the sequence number of this message's arrays in it (0:
  // none there), and the acknowledgement of the receiver's segment.
  const SegmentRef ref = sharing ? link->out.ref() : SegmentRef{};
  put(manifest, ref.pid);
  put(manifest, ref.fd);
  put(manifest, ref.token);
  put(manifest, ref.size);
  put(manifest, seq);
  put(manifest, sharing ? link->in.ack_token() : std::uint64_t{0});
  put(manifest, sharing ? link->in.ack_seq() : std::uint64_t{0});
  // The last of the peer's messages received here, and this side's doorbell.
  put(manifest, link != nullptr ? link->to_ack : std::uint64_t{0});
  put(manifest, sharing ? link->own_pid : std::uint32_t{0});
  put(manifest, sharing ? static_cast<std::int32_t>(link->own_doorbell) : std::int32_t{-1});
  std::vector<zmq::message_t> frames;
  frames.reserve(2 + raws.size());
  frames.emplace_back(env.ByteSizeLong());
  env.SerializeToArray(frames.back().data(), static_cast<int>(frames.back().size()));
  frames.emplace_back(manifest.data(), manifest.size());
  for (auto& raw : raws) {
    frames.push_back(std::move(raw));
  }
  return frames;
}

v1::Envelope decode(std::vector<zmq::message_t>& frames, std::size_t first, SharedLink* link,
                    std::vector<const double*>* finite) {
  if (frames.size() < first + 2) {
    throw messages::ProtocolError("envelope", "message has no header and manifest frames");
  }
  v1::Envelope env;
  const auto& header = frames[first];
  if (!env.ParseFromArray(header.data(), static_cast<int>(header.size()))) {
    throw messages::ProtocolError("envelope", "not a valid wurster.v1.Envelope (" +
                                                  std::to_string(header.size()) + " bytes)");
  }
  const auto& man = frames[first + 1];
  const char* p = static_cast<const char*>(man.data());
  const char* end = p + man.size();
  (void)take<std::uint64_t>(p, end, "message number");  // (ordering: message_number())
  const auto count = take<std::uint32_t>(p, end, "entry count");
  if (count > 64) {
    throw messages::ProtocolError("envelope.raw_manifest",
                                  "declares " + std::to_string(count) + " arrays (at most 64)");
  }
  struct Target {
    std::string name;
    std::vector<const gp::FieldDescriptor*> path;
    gp::Message* msg;
    const gp::FieldDescriptor* field;
    ElementType type;
    std::uint64_t n;
    std::uint64_t offset;
  };
  std::vector<Target> targets;
  std::size_t framed = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    const auto depth = take<std::uint32_t>(p, end, "path depth");
    if (depth == 0 || depth > 8) {
      throw messages::ProtocolError("envelope.raw_manifest", "bad path depth");
    }
    gp::Message* msg = &env;
    std::string name;
    const gp::FieldDescriptor* f = nullptr;
    std::vector<const gp::FieldDescriptor*> fields;
    for (std::uint32_t level = 0; level < depth; ++level) {
      const auto number = take<std::int32_t>(p, end, "path");
      f = msg->GetDescriptor()->FindFieldByNumber(number);
      if (f == nullptr) {
        throw messages::ProtocolError("envelope.raw_manifest", "unknown field number " +
                                                                   std::to_string(number) + " in " +
                                                                   msg->GetDescriptor()->name());
      }
      name += (name.empty() ? "" : ".") + f->name();
      fields.push_back(f);
      if (level + 1 < depth) {
        if (f->cpp_type() != gp::FieldDescriptor::CPPTYPE_MESSAGE || f->is_repeated()) {
          throw messages::ProtocolError(name, "is not a sub-message");
        }
        msg = msg->GetReflection()->MutableMessage(msg, f);
      }
    }
    const auto type = take<std::uint32_t>(p, end, "element type");
    const auto n = take<std::uint64_t>(p, end, "element count");
    const auto offset = take<std::uint64_t>(p, end, "array offset");
    if (!f->is_repeated() ||
        (type == kDouble && f->cpp_type() != gp::FieldDescriptor::CPPTYPE_DOUBLE) ||
        (type == kUint64 && f->cpp_type() != gp::FieldDescriptor::CPPTYPE_UINT64) ||
        (type != kDouble && type != kUint64)) {
      throw messages::ProtocolError(name, "raw array type does not match the field");
    }
    if (n > messages::kMaxCount * 3) {
      throw messages::ProtocolError(name, "raw array declares " + std::to_string(n) +
                                              " values (at most " +
                                              std::to_string(messages::kMaxCount * 3) + ")");
    }
    const std::uint64_t elem = type == kDouble ? sizeof(double) : sizeof(std::uint64_t);
    if (link != nullptr && link->max_array_bytes > 0 && n * elem > link->max_array_bytes) {
      throw messages::ProtocolError(name, "raw array declares " + std::to_string(n) + " values (" +
                                              std::to_string(n * elem) + " bytes), more than the " +
                                              std::to_string(link->max_array_bytes) +
                                              " bytes a message part may have");
    }
    if (offset == kInFrame) {
      ++framed;
    }
    targets.push_back({name, std::move(fields), msg, f, static_cast<ElementType>(type), n, offset});
  }
  // An entry whose path goes through another member of a oneof (the payload, Ready's
  // initial state) than an earlier entry's has switched it, deleting the message the
  // earlier entry points into (found by fuzz/fuzz_frames.cpp: a use after free). So every
  // path must still be set now, and each entry's message is looked up again.
  for (auto& t : targets) {
    gp::Message* msg = &env;
    for (std::size_t level = 0; level + 1 < t.path.size(); ++level) {
      const gp::FieldDescriptor* f = t.path[level];
      const gp::OneofDescriptor* oneof = f->containing_oneof();
      if (oneof != nullptr && !msg->GetReflection()->HasField(*msg, f)) {
        throw messages::ProtocolError(t.name, "raw array in '" + f->name() +
                                                  "', but another member of the oneof '" +
                                                  oneof->name() + "' holds the other arrays");
      }
      msg = msg->GetReflection()->MutableMessage(msg, f);
    }
    t.msg = msg;
  }
  SegmentRef ref;
  ref.pid = take<std::uint32_t>(p, end, "segment pid");
  ref.fd = take<std::int32_t>(p, end, "segment fd");
  ref.token = take<std::uint64_t>(p, end, "segment token");
  ref.size = take<std::uint64_t>(p, end, "segment size");
  const auto seq = take<std::uint64_t>(p, end, "segment sequence");
  const auto ack_token = take<std::uint64_t>(p, end, "acknowledged token");
  const auto ack_seq = take<std::uint64_t>(p, end, "acknowledged sequence");
  const auto ack_message = take<std::uint64_t>(p, end, "acknowledged message");
  const auto doorbell_pid = take<std::uint32_t>(p, end, "doorbell pid");
  const auto doorbell_fd = take<std::int32_t>(p, end, "doorbell fd");
  if (p != end) {
    throw messages::ProtocolError("envelope.raw_manifest", "has trailing bytes");
  }
  if (frames.size() != first + 2 + framed) {
    throw messages::ProtocolError("envelope.raw_manifest",
                                  "declares " + std::to_string(framed) +
                                      " raw array frames, message has " +
                                      std::to_string(frames.size() - first - 2));
  }
  const bool sharing = link != nullptr && link->enabled;
  if (sharing) {
    link->out.acknowledge(ack_token, ack_seq);
  }
  if (link != nullptr) {
    link->acked = std::max(link->acked, ack_message);
  }
  const std::byte* shared = sharing ? link->in.attach(ref) : nullptr;
  if (sharing) {
    (void)link->open_peer_doorbell(doorbell_pid, doorbell_fd);
  }
  std::size_t next_frame = first + 2;
  for (const auto& t : targets) {
    const std::size_t elem = t.type == kDouble ? sizeof(double) : sizeof(std::uint64_t);
    const std::size_t bytes = t.n * elem;
    const void* src = nullptr;
    if (t.offset == kInFrame) {
      const auto& raw = frames[next_frame++];
      if (raw.size() != bytes) {
        throw messages::ProtocolError(t.name, "raw array frame has " + std::to_string(raw.size()) +
                                                  " bytes, declared " + std::to_string(t.n) +
                                                  " values of " + std::to_string(elem) + " bytes");
      }
      src = raw.data();
    } else {
      if (shared == nullptr || seq == 0) {
        throw messages::ProtocolError(
            t.name, "lies in a shared-memory segment this process has not mapped (token " +
                        std::to_string(ref.token) + ", sequence " + std::to_string(seq) + ")");
      }
      if (t.offset > link->in.size() || bytes > link->in.size() - t.offset) {
        throw messages::ProtocolError(t.name, "shared-memory array of " + std::to_string(bytes) +
                                                  " bytes at offset " + std::to_string(t.offset) +
                                                  " runs past the segment's " +
                                                  std::to_string(link->in.size()) + " bytes");
      }
      src = shared + t.offset;
    }
    const gp::Reflection* r = t.msg->GetReflection();
    const int n = static_cast<int>(t.n);
    // The copy below fills a field that is empty: a field the header (or an earlier entry)
    // already filled would be written past the room reserved for it.
    if (r->FieldSize(*t.msg, t.field) != 0) {
      throw messages::ProtocolError(t.name,
                                    "raw array for a field that already has values "
                                    "(in the header or an earlier raw array)");
    }
    if (t.type == kDouble) {
      auto* rf = r->MutableRepeatedField<double>(t.msg, t.field);
      rf->Reserve(n);
      double* dst = rf->AddNAlreadyReserved(n);
      // Copied in blocks that stay in L1, each checked finite right after: saves the
      // validator a second pass over megabytes (it still names the first bad value).
      constexpr std::size_t kBlock = 2048;
      bool finite_all = true;
      for (std::size_t at = 0; at < t.n; at += kBlock) {
        const std::size_t m = std::min<std::size_t>(kBlock, t.n - at);
        std::memcpy(dst + at, static_cast<const double*>(src) + at, m * sizeof(double));
        finite_all = messages::all_finite(dst + at, m) && finite_all;
      }
      if (finite_all && finite != nullptr) {
        finite->push_back(dst);
      }
    } else {
      auto* rf = r->MutableRepeatedField<std::uint64_t>(t.msg, t.field);
      rf->Reserve(n);
      std::memcpy(rf->AddNAlreadyReserved(n), src, bytes);
    }
  }
  if (sharing && seq != 0) {
    link->in.consumed(seq);
  }
  return env;
}

std::uint64_t message_number(const zmq::message_t& manifest) {
  std::uint64_t n = 0;
  if (manifest.size() >= sizeof n) {
    std::memcpy(&n, manifest.data(), sizeof n);
  }
  return n;
}

}  // namespace wurster::transport::detail
