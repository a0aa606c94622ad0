#include "wurster/transport/keys.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "wurster/messages/protocol.hpp"

namespace wurster::transport {

namespace {

constexpr std::size_t kZ85Key = 40;  // Z85 text of a 32-byte CURVE key

// Largest key file read (a coupler file with every role is under 400 bytes).
constexpr std::size_t kMaxKeyFile = 16384;

const v1::Role kRoles[] = {v1::ROLE_COUPLER, v1::ROLE_DEM, v1::ROLE_CFD, v1::ROLE_DRYING};

v1::Role role_of_name(const std::string& name) {
  for (const auto r : kRoles) {
    if (messages::role_name(r) == name) {
      return r;
    }
  }
  return v1::ROLE_UNSPECIFIED;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) {
    return "";
  }
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// A Z85 key of 40 characters that decodes to 32 bytes; else KeyError naming `where`.
void check_key(const std::string& key, const std::string& where) {
  std::uint8_t raw[32];
  if (key.size() != kZ85Key || zmq_z85_decode(raw, key.c_str()) == nullptr) {
    throw KeyError(where + ": expected a CURVE key of " + std::to_string(kZ85Key) +
                   " Z85 characters, got " + std::to_string(key.size()) + " characters");
  }
}

}  // namespace

KeyPair generate_key_pair() {
  char pub[kZ85Key + 1] = {};
  char sec[kZ85Key + 1] = {};
  if (zmq_curve_keypair(pub, sec) != 0) {
    throw KeyError(std::string("cannot make a CURVE key pair: ") + zmq_strerror(zmq_errno()) +
                   " (this ZeroMQ is built without CURVE)");
  }
  return {pub, sec};
}

RunKeys generate_run_keys(const std::vector<v1::Role>& roles) {
  RunKeys k;
  k.coupler = generate_key_pair();
  for (const auto r : roles) {
    k.nodes[r] = generate_key_pair();
  }
  return k;
}

std::string key_file_text(const RunKeys& keys, v1::Role role) {
  std::ostringstream os;
  const std::string name = messages::role_name(role);
  os << "# Wurster run key of " << name
     << ". Secret: keep it readable by its owner only (mode 0600).\n"
     << "role: " << name << "\n";
  if (role == v1::ROLE_COUPLER) {
    os << "public: " << keys.coupler.public_key << "\n"
       << "secret: " << keys.coupler.secret_key << "\n";
    for (const auto& [r, pair] : keys.nodes) {
      os << "node " << messages::role_name(r) << ": " << pair.public_key << "\n";
    }
    return os.str();
  }
  const auto it = keys.nodes.find(role);
  if (it == keys.nodes.end()) {
    throw KeyError("no key was made for " + name);
  }
  os << "public: " << it->second.public_key << "\n"
     << "secret: " << it->second.secret_key << "\n"
     << "coupler: " << keys.coupler.public_key << "\n";
  return os.str();
}

Security parse_key_file(const std::string& text, const std::string& origin, v1::Role role) {
  Security s;
  std::string file_role;
  std::istringstream in(text);
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    const std::string where = origin + ":" + std::to_string(no);
    line = trim(line);
    if (line.empty() || line[0] == '#') {  // (only whole lines: '#' is a Z85 character)
      continue;
    }
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      throw KeyError(where + ": expected 'name: value'");
    }
    const std::string key = trim(line.substr(0, colon));
    const std::string value = trim(line.substr(colon + 1));
    if (key == "role") {
      file_role = value;
    } else if (key == "public") {
      check_key(value, where + ": public");
      s.own.public_key = value;
    } else if (key == "secret") {
      check_key(value, where + ": secret");
      s.own.secret_key = value;
    } else if (key == "coupler") {
      check_key(value, where + ": coupler");
      s.coupler_key = value;
    } else if (key.rfind("node ", 0) == 0) {
      const std::string rn = trim(key.substr(5));
      const v1::Role r = role_of_name(rn);
      if (r == v1::ROLE_UNSPECIFIED || r == v1::ROLE_COUPLER) {
        throw KeyError(where + ": '" + rn +
                       "' is no node role (allowed: dem-node, cfd-node, drying-node)");
      }
      check_key(value, where + ": " + key);
      if (!s.nodes.emplace(value, r).second) {
        throw KeyError(where + ": this key is already given to " +
                       messages::role_name(s.nodes.at(value)) + " (one key, one role)");
      }
    } else {
      throw KeyError(where + ": unknown entry '" + messages::printable(key) +
                     "' (allowed: role, public, secret, coupler, node ROLE)");
    }
  }
  const std::string want = messages::role_name(role);
  if (file_role != want) {
    throw KeyError(origin + ": role: is '" + messages::printable(file_role) +
                   "', this process is " + want + " (each process takes its own key file)");
  }
  if (s.own.public_key.empty() || s.own.secret_key.empty()) {
    throw KeyError(origin + ": needs both 'public:' and 'secret:'");
  }
  char derived[kZ85Key + 1] = {};
  if (zmq_curve_public(derived, s.own.secret_key.c_str()) != 0 || s.own.public_key != derived) {
    throw KeyError(origin + ": 'public:' is not the public key of 'secret:'");
  }
  if (role == v1::ROLE_COUPLER) {
    if (s.nodes.empty()) {
      throw KeyError(origin + ": a coupler key file needs at least one 'node ROLE: KEY' line");
    }
    if (!s.coupler_key.empty()) {
      throw KeyError(origin + ": 'coupler:' belongs in a node's key file");
    }
  } else {
    if (s.coupler_key.empty()) {
      throw KeyError(origin + ": a node key file needs 'coupler:' (the coupler's public key)");
    }
    if (!s.nodes.empty()) {
      throw KeyError(origin + ": 'node ROLE:' lines belong in the coupler's key file");
    }
  }
  return s;
}

Security read_key_file(const std::string& path, v1::Role role) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    throw KeyError("cannot open key file " + path + ": " + std::strerror(errno));
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw KeyError("key file " + path + " is not a regular file");
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    std::ostringstream os;
    os << "key file " << path << " has mode 0" << std::oct << (st.st_mode & 0777)
       << ": a secret key must be readable by its owner only (chmod 600 " << path << ")";
    throw KeyError(os.str());
  }
  if (static_cast<std::uint64_t>(st.st_size) > kMaxKeyFile) {
    ::close(fd);
    throw KeyError("key file " + path + " has " + std::to_string(st.st_size) +
                   " bytes (a key file has under " + std::to_string(kMaxKeyFile) + ")");
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  const ssize_t n = ::read(fd, text.data(), text.size());
  ::close(fd);
  if (n != static_cast<ssize_t>(text.size())) {
    throw KeyError("cannot read key file " + path);
  }
  return parse_key_file(text, path, role);
}

Security read_key_fd(int fd, v1::Role role) {
  std::string text;
  char buf[4096];
  while (text.size() <= kMaxKeyFile) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      break;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return parse_key_file(text, "key descriptor " + std::to_string(fd), role);
}

void write_key_file(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw KeyError("cannot create key file " + path + ": " + std::strerror(errno) +
                   (errno == EEXIST ? " (an existing key file is never replaced)" : ""));
  }
  const bool ok = ::fchmod(fd, 0600) == 0 &&
                  ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!ok) {
    throw KeyError("cannot write key file " + path + ": " + std::strerror(errno));
  }
}

int key_fd(const std::string& text) {
  const int fd = memfd_create("wurster-key", 0);
  if (fd < 0) {
    throw KeyError(std::string("cannot create a key descriptor: ") + std::strerror(errno));
  }
  if (::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size()) ||
      ::lseek(fd, 0, SEEK_SET) != 0) {
    ::close(fd);
    throw KeyError(std::string("cannot write a key descriptor: ") + std::strerror(errno));
  }
  return fd;
}

bool is_tcp(const std::string& endpoint) { return endpoint.rfind("tcp://", 0) == 0; }

}  // namespace wurster::transport
