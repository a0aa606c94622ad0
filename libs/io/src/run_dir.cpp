#include "wurster/io/run_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "wurster/io/io_error.hpp"
#include "wurster/io/recovery.hpp"

namespace fs = std::filesystem;

namespace wurster::io {

namespace {

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

}  // namespace

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);
}

RunLock& RunLock::operator=(RunLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

RunLock mark_run_dir(const fs::path& dir, const std::string& run_id) {
  const fs::path marker = dir / kRunMarker;
  // Written in place, not renamed: a rename would give the file a new inode and leave the
  // lock of a process that holds the old one behind.
  const int fd = ::open(marker.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) throw IoError("cannot create " + marker.string() + ": " + errno_text(errno));
  RunLock lock(fd);
  if (::flock(fd, LOCK_SH) != 0) {
    throw IoError("cannot lock " + marker.string() + ": " + errno_text(errno));
  }
  const std::string text =
      "Wurster run directory (wurster run writes this file; --overwrite "
      "replaces only folders that hold it)\nrun_id: " +
      run_id + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    throw IoError("cannot write " + marker.string() + ": " + errno_text(errno));
  }
  return lock;
}

RunLock lock_run_dir(const fs::path& dir) {
  const int fd = ::open((dir / kRunMarker).c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return RunLock();
  RunLock lock(fd);
  if (::flock(fd, LOCK_SH) != 0) return RunLock();
  return lock;
}

bool is_run_dir(const fs::path& dir) {
  std::error_code ec;
  return fs::symlink_status(dir, ec).type() == fs::file_type::directory &&
         fs::symlink_status(dir / kRunMarker, ec).type() == fs::file_type::regular;
}

bool run_in_use(const fs::path& dir) {
  const int fd = ::open((dir / kRunMarker).c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // also drops the exclusive lock if it was granted
  return busy;
}

bool has_write_flags(const std::string& path) {
  // HDF5 file format specification 3.0, section II.A: the superblock starts with the
  // 8-byte signature; in versions 2 and 3 byte 11 holds the file consistency flags (bit 0
  // write access, bit 2 SWMR write access). Our writers put the superblock at offset 0
  // (no user block) in version 3, which SWMR needs.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  std::array<unsigned char, 12> head{};
  const ssize_t n = ::pread(fd, head.data(), head.size(), 0);
  ::close(fd);
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  if (n != static_cast<ssize_t>(head.size()) || std::memcmp(head.data(), kSignature, 8) != 0) {
    return false;
  }
  return head[8] >= 2 && head[11] != 0;
}

std::vector<std::string> marked_run_files(const fs::path& dir) {
  std::vector<std::string> marked;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string p = entry.path().string();
    if (entry.path().extension() != ".h5" ||
        entry.path().filename().string().ends_with(".xdmf.h5") || !entry.is_regular_file(ec) ||
        !has_write_flags(p)) {
      continue;
    }
    marked.push_back(p);
  }
  if (ec) throw IoError("cannot list " + dir.string() + ": " + ec.message());
  std::sort(marked.begin(), marked.end());
  return marked;
}

std::vector<std::string> repair_run_dir(const fs::path& dir) {
  if (run_in_use(dir)) {
    throw IoError("the run in " + dir.string() +
                  " is still going (a process holds its .wurster-run); nothing was changed");
  }
  // Listed first: the reader index (*.xdmf.h5) each rebuild writes is not a run file.
  auto cleared = marked_run_files(dir);  // not const: returned by move
  for (const auto& p : cleared) {
    clear_write_flags(p);
    rebuild_reader_index(p);  // the killed writer left no index for ParaView and meshio
  }
  return cleared;
}

}  // namespace wurster::io
