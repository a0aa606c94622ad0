#pragma once
// Checkpoints: state files written atomically and the manifest that makes a checkpoint
// exist. Used by the coupler (its own state, the manifest), by each node (its state file)
// and by the launcher (finding the latest complete checkpoint for --restart).
//
// Layout: <run dir>/checkpoints/step-<12 digits>/ holds one state file per process
// (coupler.state, dem.state, cfd.state, drying.state) and MANIFEST. The coupler writes
// MANIFEST last, after every process has reported its file written, listing each file
// with its size and FNV-1a 64 checksum. A checkpoint counts only when MANIFEST exists and
// every file it lists has that size and checksum; anything else is a checkpoint that was
// being written when the run died, and is ignored.
//
// State file format (little-endian): "WURSTST1" magic, then entries of
//   u32 name length, name bytes, u8 type (0 f64, 1 u64, 2 bytes), u64 element count, data,
// then the u64 FNV-1a checksum of everything before it. Values are stored bit for bit, so
// a restored state is identical to the saved one.
//
// Atomic writes: every file goes to "<name>.tmp", is fsynced, renamed over the final
// name, and the folder is fsynced, so after a crash (SIGKILL, power loss) a file is
// either absent or complete, never half written.
// Depends on the standard library only.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace wurster::node {

/// A checkpoint or state file that cannot be written or read; the message names the file.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// FNV-1a 64-bit hash of bytes, continuing from `h`.
[[nodiscard]] std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL);

/// Writes `bytes` to `path` atomically (temp file, fsync, rename, fsync of the folder).
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// fsyncs a folder so that renames and removals in it are durable.
void fsync_directory(const std::filesystem::path& dir);

/// Collects named arrays and writes them as one state file.
class StateWriter {
 public:
  void add(const std::string& name, std::span<const double> values);
  void add(const std::string& name, std::span<const std::uint64_t> values);
  void add(const std::string& name, double value) { add(name, std::span<const double>(&value, 1)); }
  void add_u64(const std::string& name, std::uint64_t value) {
    add(name, std::span<const std::uint64_t>(&value, 1));
  }
  void add_bytes(const std::string& name, std::string_view bytes);
  /// Writes the file atomically; returns its size in bytes.
  std::uint64_t commit(const std::filesystem::path& path) const;

 private:
  void entry(const std::string& name, std::uint8_t type, std::uint64_t count, const void* data,
             std::size_t bytes);
  std::string buf_;
};

/// Reads a state file; the whole file is checked (magic, checksum) on construction.
class StateReader {
 public:
  explicit StateReader(const std::filesystem::path& path);
  [[nodiscard]] bool has(const std::string& name) const { return entries_.count(name) != 0; }
  [[nodiscard]] std::vector<double> f64(const std::string& name) const;
  /// The f64 array `name`, which must hold exactly `count` values (CheckpointError naming
  /// the file, the entry, its length and `count` otherwise).
  [[nodiscard]] std::vector<double> f64(const std::string& name, std::size_t count) const;
  [[nodiscard]] std::vector<std::uint64_t> u64(const std::string& name) const;
  [[nodiscard]] double scalar(const std::string& name) const;
  [[nodiscard]] std::uint64_t scalar_u64(const std::string& name) const;
  [[nodiscard]] std::string bytes(const std::string& name) const;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct Entry {
    std::uint8_t type;
    std::uint64_t count;
    std::size_t offset;
    std::size_t size;
  };
  const Entry& find(const std::string& name, std::uint8_t type) const;
  std::string path_;
  std::string data_;
  std::map<std::string, Entry> entries_;
};

/// Some double members of a record, in the order one f64 entry of a state file holds them:
/// the writer (pack_fields) and the reader (unpack_fields) of the entry name the order once.
template <class T, std::size_t N>
using DoubleFields = std::array<double T::*, N>;

/// Appends the `fields` of `record` to `out`, in their order.
template <class T, std::size_t N>
void pack_fields(const T& record, const DoubleFields<T, N>& fields, std::vector<double>& out) {
  for (const auto f : fields) out.push_back(record.*f);
}

/// The `fields` of `record` from values[at], values[at + 1], ... (the caller checks that
/// they are there, e.g. with StateReader::f64(name, count); std::out_of_range if not).
template <class T, std::size_t N>
void unpack_fields(const std::vector<double>& values, std::size_t at,
                   const DoubleFields<T, N>& fields, T& record) {
  for (std::size_t k = 0; k < N; ++k) record.*fields[k] = values.at(at + k);
}

/// One file of a checkpoint as the manifest records it.
struct ManifestEntry {
  std::string file;  ///< name inside the checkpoint folder
  std::uint64_t size = 0;
  std::uint64_t checksum = 0;
};

/// The folder of the checkpoint taken after coupling step `step`.
[[nodiscard]] std::filesystem::path checkpoint_dir(const std::filesystem::path& run_dir,
                                                   std::uint64_t step);

/// Size and checksum of a file (CheckpointError if unreadable).
[[nodiscard]] ManifestEntry describe_file(const std::filesystem::path& dir,
                                          const std::string& file);

/// Writes MANIFEST into `dir` (atomically): the step, the time and the files.
void write_manifest(const std::filesystem::path& dir, std::uint64_t step, double time,
                    const std::vector<ManifestEntry>& files);

/// A complete checkpoint found on disk.
struct FoundCheckpoint {
  std::filesystem::path dir;
  std::uint64_t step = 0;
  double time = 0.0;
};

/// Checks one checkpoint folder: nullopt with `why` set if it is not complete.
[[nodiscard]] std::optional<FoundCheckpoint> verify_checkpoint(const std::filesystem::path& dir,
                                                               std::string* why = nullptr);

/// The complete checkpoint of the highest step under <run_dir>/checkpoints; incomplete
/// ones are listed in `skipped` (folder and reason).
[[nodiscard]] std::optional<FoundCheckpoint> latest_checkpoint(
    const std::filesystem::path& run_dir, std::vector<std::string>* skipped = nullptr);

/// Removes every checkpoint folder except the `keep` newest complete ones (incomplete ones
/// too: call it only when no checkpoint is being written). The manifest of a folder goes
/// first, so a removal cut short leaves no folder that looks complete but lacks files.
void prune_checkpoints(const std::filesystem::path& run_dir, std::size_t keep);

}  // namespace wurster::node
