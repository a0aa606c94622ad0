#include "frames.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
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
};

void put(std::string& out, const void* p, std::size_t n) {
  out.append(static_cast<const char*>(p), n);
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

// Moves large arrays of `msg` (and of its set sub-messages) into frames.
void extract(gp::Message& msg, std::vector<std::int32_t>& path, std::vector<Entry>& entries,
             std::vector<zmq::message_t>& raws) {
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
      if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_DOUBLE) {
        const auto& rf = r->GetRepeatedField<double>(msg, f);
        raws.emplace_back(rf.data(), sizeof(double) * static_cast<std::size_t>(n));
        entries.push_back({path, kDouble, static_cast<std::uint64_t>(n)});
        r->ClearField(&msg, f);
      } else if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_UINT64) {
        const auto& rf = r->GetRepeatedField<std::uint64_t>(msg, f);
        raws.emplace_back(rf.data(), sizeof(std::uint64_t) * static_cast<std::size_t>(n));
        entries.push_back({path, kUint64, static_cast<std::uint64_t>(n)});
        r->ClearField(&msg, f);
      }
      path.pop_back();
    } else if (f->cpp_type() == gp::FieldDescriptor::CPPTYPE_MESSAGE && r->HasField(msg, f)) {
      path.push_back(f->number());
      extract(*r->MutableMessage(&msg, f), path, entries, raws);
      path.pop_back();
    }
  }
}

}  // namespace

std::vector<zmq::message_t> encode(v1::Envelope env) {
  std::vector<Entry> entries;
  std::vector<zmq::message_t> raws;
  std::vector<std::int32_t> path;
  extract(env, path, entries, raws);
  std::string manifest;
  const auto count = static_cast<std::uint32_t>(entries.size());
  put(manifest, &count, sizeof(count));
  for (const auto& e : entries) {
    const auto depth = static_cast<std::uint32_t>(e.path.size());
    put(manifest, &depth, sizeof(depth));
    put(manifest, e.path.data(), sizeof(std::int32_t) * e.path.size());
    put(manifest, &e.type, sizeof(e.type));
    put(manifest, &e.count, sizeof(e.count));
  }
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

v1::Envelope decode(std::vector<zmq::message_t>& frames, std::size_t first) {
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
  const auto count = take<std::uint32_t>(p, end, "entry count");
  if (frames.size() != first + 2 + count) {
    throw messages::ProtocolError("envelope.raw_manifest",
                                  "declares " + std::to_string(count) + " raw arrays, message has " +
                                      std::to_string(frames.size() - first - 2));
  }
  for (std::uint32_t k = 0; k < count; ++k) {
    const auto depth = take<std::uint32_t>(p, end, "path depth");
    if (depth == 0 || depth > 8) {
      throw messages::ProtocolError("envelope.raw_manifest", "bad path depth");
    }
    gp::Message* msg = &env;
    std::string name;
    const gp::FieldDescriptor* f = nullptr;
    for (std::uint32_t level = 0; level < depth; ++level) {
      const auto number = take<std::int32_t>(p, end, "path");
      f = msg->GetDescriptor()->FindFieldByNumber(number);
      if (f == nullptr) {
        throw messages::ProtocolError("envelope.raw_manifest",
                                      "unknown field number " + std::to_string(number) + " in " +
                                          msg->GetDescriptor()->name());
      }
      name += (name.empty() ? "" : ".") + f->name();
      if (level + 1 < depth) {
        if (f->cpp_type() != gp::FieldDescriptor::CPPTYPE_MESSAGE || f->is_repeated()) {
          throw messages::ProtocolError(name, "is not a sub-message");
        }
        msg = msg->GetReflection()->MutableMessage(msg, f);
      }
    }
    const auto type = take<std::uint32_t>(p, end, "element type");
    const auto n = take<std::uint64_t>(p, end, "element count");
    const auto& raw = frames[first + 2 + k];
    const std::size_t elem = type == kDouble ? sizeof(double) : sizeof(std::uint64_t);
    if (!f->is_repeated() ||
        (type == kDouble && f->cpp_type() != gp::FieldDescriptor::CPPTYPE_DOUBLE) ||
        (type == kUint64 && f->cpp_type() != gp::FieldDescriptor::CPPTYPE_UINT64) ||
        (type != kDouble && type != kUint64)) {
      throw messages::ProtocolError(name, "raw array type does not match the field");
    }
    if (n > messages::kMaxCount * 3 || raw.size() != n * elem) {
      throw messages::ProtocolError(name, "raw array frame has " + std::to_string(raw.size()) +
                                              " bytes, declared " + std::to_string(n) +
                                              " values of " + std::to_string(elem) + " bytes");
    }
    const gp::Reflection* r = msg->GetReflection();
    if (type == kDouble) {
      auto* rf = r->MutableRepeatedField<double>(msg, f);
      rf->Reserve(static_cast<int>(n));
      std::memcpy(rf->AddNAlreadyReserved(static_cast<int>(n)), raw.data(), raw.size());
    } else {
      auto* rf = r->MutableRepeatedField<std::uint64_t>(msg, f);
      rf->Reserve(static_cast<int>(n));
      std::memcpy(rf->AddNAlreadyReserved(static_cast<int>(n)), raw.data(), raw.size());
    }
  }
  if (p != end) {
    throw messages::ProtocolError("envelope.raw_manifest", "has trailing bytes");
  }
  return env;
}

}  // namespace wurster::transport::detail
