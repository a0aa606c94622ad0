#pragma once
// The frames of one ZeroMQ message as one fuzz input: each frame is a 4-byte little-endian
// length and that many bytes; a length beyond the end takes the bytes that are left.
// fuzz_frames splits inputs this way, fuzz_make_seeds joins encoded messages this way.

#include <cstdint>
#include <string>
#include <vector>
#include <zmq.hpp>

namespace wurster::fuzz {

inline std::vector<zmq::message_t> split_frames(const std::uint8_t* data, std::size_t size) {
  std::vector<zmq::message_t> frames;
  std::size_t at = 0;
  while (at + 4 <= size && frames.size() < 80) {
    std::size_t n = 0;
    for (int k = 0; k < 4; ++k) n |= static_cast<std::size_t>(data[at + k]) << (8 * k);
    at += 4;
    if (n > size - at) n = size - at;
    frames.emplace_back(data + at, n);
    at += n;
  }
  return frames;
}

inline std::string join_frames(const std::vector<zmq::message_t>& frames) {
  std::string out;
  for (const auto& f : frames) {
    const auto n = static_cast<std::uint32_t>(f.size());
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((n >> (8 * k)) & 0xFFU));
    out.append(static_cast<const char*>(f.data()), f.size());
  }
  return out;
}

}  // namespace wurster::fuzz
