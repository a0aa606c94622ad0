#include "wurster/node/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace wurster::node {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kMagic = "WURSTST1";
constexpr std::uint8_t kF64 = 0, kU64 = 1, kBytes = 2;
constexpr const char* kManifest = "MANIFEST";

[[noreturn]] void fail_errno(const std::string& what, const fs::path& p, int err) {
  throw CheckpointError(what + " '" + p.string() + "': " + std::strerror(err));
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw CheckpointError("cannot open '" + path.string() + "'");
  }
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) {
    throw CheckpointError("cannot read '" + path.string() + "'");
  }
  return os.str();
}

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <class T>
T get(const std::string& in, std::size_t& pos, const std::string& path) {
  if (pos + sizeof(T) > in.size()) {
    throw CheckpointError("state file '" + path + "' is truncated");
  }
  T v;
  std::memcpy(&v, in.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << v;
  return os.str();
}

std::optional<std::uint64_t> step_of_dir(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.rfind("step-", 0) != 0 || name.size() != 17) {
    return std::nullopt;
  }
  std::uint64_t s = 0;
  for (std::size_t i = 5; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') {
      return std::nullopt;
    }
    s = s * 10 + static_cast<std::uint64_t>(name[i] - '0');
  }
  return s;
}

}  // namespace

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

void fsync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    fail_errno("cannot open folder", dir, errno);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail_errno("cannot fsync folder", dir, err);
  }
  ::close(fd);
}

void write_file_atomically(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    fail_errno("cannot create", tmp, errno);
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail_errno("cannot write", tmp, err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail_errno("cannot fsync", tmp, err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail_errno("cannot close", tmp, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail_errno("cannot rename '" + tmp.string() + "' to", path, err);
  }
  fsync_directory(path.parent_path().empty() ? fs::path(".") : path.parent_path());
}

void StateWriter::entry(const std::string& name, std::uint8_t type, std::uint64_t count,
                        const void* data, std::size_t bytes) {
  if (buf_.empty()) {
    buf_.append(kMagic);
  }
  put(buf_, static_cast<std::uint32_t>(name.size()));
  buf_.append(name);
  put(buf_, type);
  put(buf_, count);
  buf_.append(static_cast<const char*>(data), bytes);
}

void StateWriter::add(const std::string& name, std::span<const double> values) {
  entry(name, kF64, values.size(), values.data(), values.size_bytes());
}

void StateWriter::add(const std::string& name, std::span<const std::uint64_t> values) {
  entry(name, kU64, values.size(), values.data(), values.size_bytes());
}

void StateWriter::add_bytes(const std::string& name, std::string_view bytes) {
  entry(name, kBytes, bytes.size(), bytes.data(), bytes.size());
}

std::uint64_t StateWriter::commit(const fs::path& path) const {
  std::string out = buf_.empty() ? std::string(kMagic) : buf_;
  const std::uint64_t sum = fnv1a(out);
  put(out, sum);
  write_file_atomically(path, out);
  return out.size();
}

StateReader::StateReader(const fs::path& path) : path_(path.string()), data_(read_all(path)) {
  if (data_.size() < kMagic.size() + 8 || data_.compare(0, kMagic.size(), kMagic) != 0) {
    throw CheckpointError("'" + path_ + "' is not a Wurster state file (bad magic or too short)");
  }
  const std::size_t body = data_.size() - 8;
  std::size_t pos = body;
  const auto sum = get<std::uint64_t>(data_, pos, path_);
  if (fnv1a(std::string_view(data_).substr(0, body)) != sum) {
    throw CheckpointError("state file '" + path_ + "' fails its checksum (damaged)");
  }
  pos = kMagic.size();
  while (pos < body) {
    const auto len = get<std::uint32_t>(data_, pos, path_);
    if (pos + len > body) {
      throw CheckpointError("state file '" + path_ + "' is truncated");
    }
    std::string name = data_.substr(pos, len);
    pos += len;
    Entry e{};
    e.type = get<std::uint8_t>(data_, pos, path_);
    e.count = get<std::uint64_t>(data_, pos, path_);
    const std::size_t elem = e.type == kBytes ? 1 : 8;
    e.size = static_cast<std::size_t>(e.count) * elem;
    e.offset = pos;
    if (pos + e.size > body) {
      throw CheckpointError("state file '" + path_ + "': entry '" + name + "' is truncated");
    }
    pos += e.size;
    entries_[name] = e;
  }
}

const StateReader::Entry& StateReader::find(const std::string& name, std::uint8_t type) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) {
    throw CheckpointError("state file '" + path_ + "' has no entry '" + name + "'");
  }
  if (it->second.type != type) {
    throw CheckpointError("state file '" + path_ + "': entry '" + name + "' has another type");
  }
  return it->second;
}

std::vector<double> StateReader::f64(const std::string& name) const {
  const Entry& e = find(name, kF64);
  std::vector<double> v(e.count);
  std::memcpy(v.data(), data_.data() + e.offset, e.size);
  return v;
}

std::vector<double> StateReader::f64(const std::string& name, std::size_t count) const {
  auto v = f64(name);
  if (v.size() != count) {
    throw CheckpointError("state file '" + path_ + "': entry '" + name + "' has " +
                          std::to_string(v.size()) + " values, expected " + std::to_string(count));
  }
  return v;
}

std::vector<std::uint64_t> StateReader::u64(const std::string& name) const {
  const Entry& e = find(name, kU64);
  std::vector<std::uint64_t> v(e.count);
  std::memcpy(v.data(), data_.data() + e.offset, e.size);
  return v;
}

double StateReader::scalar(const std::string& name) const {
  const auto v = f64(name);
  if (v.size() != 1) {
    throw CheckpointError("state file '" + path_ + "': entry '" + name + "' is not one value");
  }
  return v[0];
}

std::uint64_t StateReader::scalar_u64(const std::string& name) const {
  const auto v = u64(name);
  if (v.size() != 1) {
    throw CheckpointError("state file '" + path_ + "': entry '" + name + "' is not one value");
  }
  return v[0];
}

std::string StateReader::bytes(const std::string& name) const {
  const Entry& e = find(name, kBytes);
  return data_.substr(e.offset, e.size);
}

fs::path checkpoint_dir(const fs::path& run_dir, std::uint64_t step) {
  std::ostringstream os;
  os << "step-" << std::setw(12) << std::setfill('0') << step;
  return run_dir / "checkpoints" / os.str();
}

ManifestEntry describe_file(const fs::path& dir, const std::string& file) {
  const std::string bytes = read_all(dir / file);
  return ManifestEntry{file, bytes.size(), fnv1a(bytes)};
}

void write_manifest(const fs::path& dir, std::uint64_t step, double time,
                    const std::vector<ManifestEntry>& files) {
  std::ostringstream os;
  os.precision(17);
  os << "wurster-checkpoint 1\nstep " << step << "\ntime " << time << "\n";
  for (const auto& f : files) {
    os << "file " << f.file << " " << f.size << " " << hex(f.checksum) << "\n";
  }
  os << "end\n";
  write_file_atomically(dir / kManifest, os.str());
}

std::optional<FoundCheckpoint> verify_checkpoint(const fs::path& dir, std::string* why) {
  auto no = [&](const std::string& reason) -> std::optional<FoundCheckpoint> {
    if (why != nullptr) {
      *why = reason;
    }
    return std::nullopt;
  };
  std::error_code ec;
  if (!fs::exists(dir / kManifest, ec)) {
    return no("no MANIFEST (the checkpoint was being written when the run stopped)");
  }
  std::string text;
  try {
    text = read_all(dir / kManifest);
  } catch (const CheckpointError& e) {
    return no(e.what());
  }
  std::istringstream in(text);
  std::string word;
  FoundCheckpoint found;
  found.dir = dir;
  bool header = false, ended = false, have_step = false;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    ls >> word;
    if (word == "wurster-checkpoint") {
      header = true;
    } else if (word == "step") {
      ls >> found.step;
      have_step = true;
    } else if (word == "time") {
      ls >> found.time;
    } else if (word == "file") {
      std::string name, sum;
      std::uint64_t size = 0;
      ls >> name >> size >> sum;
      ManifestEntry now;
      try {
        now = describe_file(dir, name);
      } catch (const CheckpointError&) {
        return no("file " + name + " listed in MANIFEST is missing");
      }
      if (now.size != size || hex(now.checksum) != sum) {
        return no("file " + name + " differs from MANIFEST (size or checksum)");
      }
    } else if (word == "end") {
      ended = true;
    }
  }
  if (!header || !ended || !have_step) {
    return no("MANIFEST is malformed");
  }
  return found;
}

std::optional<FoundCheckpoint> latest_checkpoint(const fs::path& run_dir,
                                                 std::vector<std::string>* skipped) {
  const fs::path root = run_dir / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    return std::nullopt;
  }
  std::vector<std::pair<std::uint64_t, fs::path>> dirs;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    if (const auto s = step_of_dir(e.path()); s && e.is_directory()) {
      dirs.emplace_back(*s, e.path());
    }
  }
  std::sort(dirs.rbegin(), dirs.rend());
  for (const auto& [step, dir] : dirs) {
    std::string why;
    if (auto c = verify_checkpoint(dir, &why)) {
      if (c->step == step) {
        return c;
      }
      why = "MANIFEST names step " + std::to_string(c->step);
    }
    if (skipped != nullptr) {
      skipped->push_back(dir.string() + ": " + why);
    }
  }
  return std::nullopt;
}

void prune_checkpoints(const fs::path& run_dir, std::size_t keep) {
  const fs::path root = run_dir / "checkpoints";
  std::error_code ec;
  std::vector<std::pair<std::uint64_t, fs::path>> dirs;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    if (const auto s = step_of_dir(e.path()); s && e.is_directory()) {
      dirs.emplace_back(*s, e.path());
    }
  }
  std::sort(dirs.rbegin(), dirs.rend());
  std::size_t kept = 0;
  for (const auto& [step, dir] : dirs) {
    // A manifest is written only after every file it lists (cheap test; the full check
    // reads every file and is left to the restart).
    if (kept < keep && fs::exists(dir / kManifest, ec)) {
      ++kept;
      continue;
    }
    fs::remove(dir / kManifest, ec);
    fs::remove_all(dir, ec);
  }
  fsync_directory(root);
}

}  // namespace wurster::node
