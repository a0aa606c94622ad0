#pragma once
// What makes a folder a Wurster run directory, and who may touch it.
//
// The launcher writes DIR/.wurster-run (the run id) when it creates a run directory, and
// it and the coupler hold a shared flock(2) on that file while the run lives; the kernel
// drops a lock with its process, however that process ends (SIGKILL included). So:
//  - `--overwrite` removes only a folder with the marker, and none whose run is alive;
//  - a run whose marker nobody holds has no writer left, and the "open for write" marks a
//    killed writer left on its .h5 files (recovery.hpp) can be cleared safely.

#include <filesystem>
#include <string>
#include <vector>

namespace wurster::io {

/// The marker's file name inside a run directory.
inline constexpr const char* kRunMarker = ".wurster-run";

/// A shared lock on a run directory's marker, held until destruction.
class RunLock {
 public:
  RunLock() = default;
  explicit RunLock(int fd) : fd_(fd) {}
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  RunLock(RunLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  RunLock& operator=(RunLock&& other) noexcept;
  /// Whether a lock is held (false: the folder had no marker).
  [[nodiscard]] bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

/// Writes (or rewrites) `dir`/.wurster-run naming `run_id` and takes a shared lock on it.
/// Throws IoError naming the file if it cannot.
[[nodiscard]] RunLock mark_run_dir(const std::filesystem::path& dir, const std::string& run_id);

/// Takes a shared lock on `dir`'s marker if it has one (the coupler, for its lifetime);
/// an unlocked RunLock if it has none.
[[nodiscard]] RunLock lock_run_dir(const std::filesystem::path& dir);

/// True when `dir` is a folder (not a link to one) holding a marker that is a plain file.
[[nodiscard]] bool is_run_dir(const std::filesystem::path& dir);

/// True when a process holds the marker's lock: the run is alive (false without marker).
[[nodiscard]] bool run_in_use(const std::filesystem::path& dir);

/// True when the .h5 at `path` carries "open for write" marks in its superblock (a writer
/// has it open, or died with it open). False for a file that is no HDF5 1.10 file.
[[nodiscard]] bool has_write_flags(const std::string& path);

/// The run's .h5 files directly in `dir` that carry write marks (has_write_flags), sorted;
/// reader indexes (*.xdmf.h5) are not run files. Throws IoError when `dir` cannot be listed.
[[nodiscard]] std::vector<std::string> marked_run_files(const std::filesystem::path& dir);

/// Clears the write marks of every marked .h5 directly in `dir` (clear_write_flags) and
/// returns their paths. Throws IoError when the run is alive (run_in_use) or a file cannot
/// be cleared. Without a marker (a coupler started by hand) the caller vouches that no
/// process writes there.
std::vector<std::string> repair_run_dir(const std::filesystem::path& dir);

}  // namespace wurster::io
