// Fuzz target: the frames of one message from a peer through the transport's decoder and the
// protocol checks, in the order the coupler and the nodes apply them (zmq_channel.cpp):
// detail::decode (header, raw-array manifest, frame sizes), messages::check_version,
// messages::validate. No shared-memory link: a stranger on TCP has none. A bad message must
// end in messages::ProtocolError. A message that passes must also encode and decode again
// to the same envelope.

#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "frame_input.hpp"
#include "frames.hpp"
#include "wurster/messages/protocol.hpp"

namespace wm = wurster::messages;
namespace wt = wurster::transport::detail;

namespace {

std::string canonical(const wurster::v1::Envelope& env) {
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  if (!env.SerializeToCodedStream(&coded)) std::abort();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto frames = wurster::fuzz::split_frames(data, size);
  wurster::v1::Envelope env;
  try {
    std::vector<const double*> finite;
    env = wt::decode(frames, 0, nullptr, &finite);
    wm::check_version(env);
    wm::validate(env, finite);
  } catch (const wm::ProtocolError&) {
    return 0;
  }
  const std::string before = canonical(env);
  try {
    auto again = wt::encode(env);
    const auto back = wt::decode(again, 0);
    if (canonical(back) != before) {
      std::fprintf(stderr, "an accepted envelope does not survive encode + decode\n");
      std::abort();
    }
  } catch (const wm::ProtocolError& e) {
    std::fprintf(stderr, "an accepted envelope, encoded again, is refused: %s\n", e.what());
    std::abort();
  }
  return 0;
}
