#pragma once
// The CURVE keys of a run: one key pair for the coupler and one per node role. The
// launcher makes them afresh for every run over tcp and hands each process its own through
// an inherited descriptor; for processes started by hand (other hosts) `wurster keys DIR`
// writes them as key files, one per process, readable by their owner only.
//
// A key file is text, one `name: value` per line; a line starting with `#` is a comment:
//   role: dem-node            the process it belongs to
//   public: <40 characters>   its CURVE key pair (Z85)
//   secret: <40 characters>
//   coupler: <40 characters>  node files: the coupler's public key
//   node dem-node: <40 ch.>   coupler file: a node's public key and the role it may play

#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/transport/channel.hpp"

namespace wurster::transport {

/// A key file that cannot be used; the message names the file, line and entry.
class KeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A fresh key pair (ZeroMQ's zmq_curve_keypair, from libsodium's random source).
[[nodiscard]] KeyPair generate_key_pair();

/// The keys of one run.
struct RunKeys {
  KeyPair coupler;
  std::map<v1::Role, KeyPair> nodes;  ///< one per node role
};

/// Keys for the coupler and each of `roles`.
[[nodiscard]] RunKeys generate_run_keys(const std::vector<v1::Role>& roles);

/// Text of the key file of `role` (v1::ROLE_COUPLER or one of keys.nodes).
[[nodiscard]] std::string key_file_text(const RunKeys& keys, v1::Role role);

/// Security of the process of `role` from key file text; `origin` names it in errors.
/// Throws KeyError if an entry is missing or malformed, a public key does not belong to
/// its secret key, or the file is another process's.
[[nodiscard]] Security parse_key_file(const std::string& text, const std::string& origin,
                                      v1::Role role);

/// Reads a key file; refuses one that is not a regular file or that its group or others
/// may read (a secret key).
[[nodiscard]] Security read_key_file(const std::string& path, v1::Role role);

/// Reads key file text from an inherited descriptor (the launcher's; closed afterwards).
[[nodiscard]] Security read_key_fd(int fd, v1::Role role);

/// Writes `text` to a new file of mode 0600 (refuses to replace an existing one).
void write_key_file(const std::string& path, const std::string& text);

/// A descriptor holding `text` (an anonymous memory file at offset 0, not closed on exec)
/// for a child process to read with read_key_fd.
[[nodiscard]] int key_fd(const std::string& text);

/// True for tcp:// endpoints (the ones that need keys).
[[nodiscard]] bool is_tcp(const std::string& endpoint);

}  // namespace wurster::transport
