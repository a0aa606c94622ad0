#include "shared_segment.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <random>

namespace wurster::transport::detail {

namespace {

constexpr std::uint64_t kMagic = 0x4d48535453525557ULL;  // "WURSTSHM", little-endian
// Largest data area a manifest may declare (a bound for a corrupt or hostile descriptor:
// 64 GiB, far above any particle state).
constexpr std::uint64_t kMaxSegment = 1ULL << 36;

// The seals of a segment: its size can change no more (nor its seals). Writes stay
// allowed: the owner writes every message's arrays into it.
constexpr int kSeals = F_SEAL_SHRINK | F_SEAL_GROW | F_SEAL_SEAL;

std::uint64_t fresh_token() {
  static std::mt19937_64 rng([] {
    std::random_device rd;
    const auto t =
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
    return (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ t ^
           (static_cast<std::uint64_t>(getpid()) << 17);
  }());
  std::uint64_t t = 0;
  while (t == 0) {
    t = rng();
  }
  return t;
}

}  // namespace

SegmentWriter::~SegmentWriter() { release(); }

void SegmentWriter::release() {
  if (map_ != nullptr) {
    munmap(map_, map_bytes_);
  }
  if (fd_ >= 0) {
    close(fd_);
  }
  map_ = nullptr;
  map_bytes_ = 0;
  fd_ = -1;
  token_ = 0;
  written_ = acked_ = 0;
  peer_maps_ = false;
}

std::byte* SegmentWriter::reserve(std::size_t bytes) {
  if (unavailable_ || bytes == 0) {
    return nullptr;
  }
  const bool idle = !peer_maps_ || acked_ == written_;  // nobody may be reading it
  if (map_ != nullptr && bytes <= map_bytes_ - kSegmentHeader) {
    return peer_maps_ && acked_ == written_ ? map_ + kSegmentHeader : nullptr;
  }
  if (!idle) {
    return nullptr;  // too small, and the peer may still be copying out of it
  }
  // A new, larger segment (a quarter of headroom so that a growing bed does not replace it
  // every step); the peer must acknowledge it before it is used.
  release();
  const std::size_t data = bytes + bytes / 4;
  const std::size_t total = (kSegmentHeader + data + 4095) / 4096 * 4096;
  // Sealed at its size: the peer maps it, and a file that shrank under a mapping would
  // kill the reader with SIGBUS on its next access (the reader refuses an unsealed one).
  fd_ = memfd_create("wurster-arrays", MFD_CLOEXEC | MFD_ALLOW_SEALING);
  if (fd_ < 0 || ftruncate(fd_, static_cast<off_t>(total)) != 0 ||
      fcntl(fd_, F_ADD_SEALS, kSeals) != 0) {
    release();
    unavailable_ = true;
    return nullptr;
  }
  void* p = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
  if (p == MAP_FAILED) {
    release();
    unavailable_ = true;
    return nullptr;
  }
  map_ = static_cast<std::byte*>(p);
  map_bytes_ = total;
  token_ = fresh_token();
  std::memcpy(map_, &kMagic, sizeof(kMagic));
  std::memcpy(map_ + sizeof(kMagic), &token_, sizeof(token_));
  return nullptr;
}

std::uint64_t SegmentWriter::commit() { return ++written_; }

SegmentRef SegmentWriter::ref() const {
  if (map_ == nullptr) {
    return {};
  }
  return {static_cast<std::uint32_t>(getpid()), fd_, token_, map_bytes_ - kSegmentHeader};
}

void SegmentWriter::acknowledge(std::uint64_t token, std::uint64_t seq) {
  if (token != 0 && token == token_) {
    peer_maps_ = true;
    acked_ = seq;
  }
}

SegmentReader::~SegmentReader() { release(); }

void SegmentReader::release() {
  if (map_ != nullptr) {
    munmap(const_cast<std::byte*>(map_), map_bytes_);
  }
  map_ = nullptr;
  map_bytes_ = data_bytes_ = 0;
  token_ = 0;
  consumed_ = 0;
}

const std::byte* SegmentReader::attach(const SegmentRef& ref) {
  if (ref.token == 0) {
    return nullptr;
  }
  if (ref.token == token_ && map_ != nullptr) {
    return ref.size == data_bytes_ ? map_ + kSegmentHeader : nullptr;
  }
  if (ref.token == refused_token_ || ref.size == 0 || ref.size > kMaxSegment) {
    return nullptr;
  }
  release();
  const std::string path = "/proc/" + std::to_string(ref.pid) + "/fd/" + std::to_string(ref.fd);
  // Non-blocking and checked to be a regular file: a descriptor naming something else on
  // this host (another machine's process) must neither block nor be mapped.
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  struct stat st {};
  const std::size_t total = kSegmentHeader + ref.size;
  // Only a segment sealed against shrinking is mapped: the peer (or anyone with its
  // descriptor) could otherwise truncate the file under the mapping, and the next read of
  // it here would die of SIGBUS.
  if (fd < 0 || fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) ||
      static_cast<std::uint64_t>(st.st_size) < total ||
      (fcntl(fd, F_GET_SEALS) & (F_SEAL_SHRINK | F_SEAL_SEAL)) != (F_SEAL_SHRINK | F_SEAL_SEAL)) {
    if (fd >= 0) {
      close(fd);
    }
    refused_token_ = ref.token;
    return nullptr;
  }
  void* p = mmap(nullptr, total, PROT_READ, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) {
    refused_token_ = ref.token;
    return nullptr;
  }
  std::uint64_t magic = 0, token = 0;
  std::memcpy(&magic, p, sizeof(magic));
  std::memcpy(&token, static_cast<const std::byte*>(p) + sizeof(magic), sizeof(token));
  if (magic != kMagic || token != ref.token) {
    munmap(p, total);
    refused_token_ = ref.token;
    return nullptr;
  }
  map_ = static_cast<const std::byte*>(p);
  map_bytes_ = total;
  data_bytes_ = ref.size;
  token_ = ref.token;
  consumed_ = 0;
  pid_ = ref.pid;
  return map_ + kSegmentHeader;
}

SharedLink::~SharedLink() {
  if (peer_doorbell >= 0) {
    close(peer_doorbell);
  }
}

bool SharedLink::open_peer_doorbell(std::uint32_t pid, std::int32_t fd) {
  if (!enabled || pid == 0 || fd < 0 || in.base() == nullptr || pid != in.pid()) {
    return peer_doorbell >= 0;
  }
  if (pid == peer_doorbell_pid && fd == peer_doorbell_fd) {
    return peer_doorbell >= 0;
  }
  if (peer_doorbell >= 0) {
    close(peer_doorbell);
    peer_doorbell = -1;
  }
  peer_doorbell_pid = pid;
  peer_doorbell_fd = fd;
  // Only a pipe (the peer's wake-up pipe) is opened, for writing; anything else is left
  // alone.
  const std::string path = "/proc/" + std::to_string(pid) + "/fd/" + std::to_string(fd);
  char target[64] = {};
  const ssize_t n = readlink(path.c_str(), target, sizeof target - 1);
  if (n <= 0 || std::string(target, static_cast<std::size_t>(n)).rfind("pipe:[", 0) != 0) {
    return false;
  }
  peer_doorbell = open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  return peer_doorbell >= 0;
}

}  // namespace wurster::transport::detail
