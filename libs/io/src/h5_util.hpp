#pragma once
// Internal helpers shared by the writers: owning HDF5 handles, error capture, appendable
// datasets, name checks, number formatting and the atomic text-file rewrite. Not
// installed; HDF5 stays out of the public headers.

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace wurster::io::detail {

/// Owns one HDF5 identifier and releases it with the matching H5*close function.
class Handle {
 public:
  /// The H5*close function that releases an identifier.
  using Closer = herr_t (*)(hid_t);

  Handle() = default;
  /// Takes ownership of `id` (which may be invalid, then nothing is released).
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  /// Moves ownership.
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  /// Moves ownership, releasing what this held.
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }

  /// The identifier (H5I_INVALID_HID when empty).
  [[nodiscard]] hid_t get() const { return id_; }
  /// Whether an identifier is held.
  [[nodiscard]] bool valid() const { return id_ >= 0; }
  /// Releases the identifier, ignoring failure (for destructors and error paths).
  void reset() noexcept {
    if (id_ >= 0 && closer_ != nullptr) {
      closer_(id_);
    }
    id_ = H5I_INVALID_HID;
  }
  /// Releases the identifier and returns the close status, so callers can report it.
  herr_t close() noexcept {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) {
      status = closer_(id_);
    }
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// While alive, stops HDF5 printing its error stack to stderr; the stack is folded into
/// the IoError message instead. Restores the previous handler on destruction.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Throws IoError "<what> '<path>': <HDF5 error stack>" and clears the stack.
[[noreturn]] void fail(const std::string& what, const std::string& path);
/// Returns `id` if valid, else fail(what, path).
hid_t check_id(hid_t id, const std::string& what, const std::string& path);
/// Does nothing if `status` >= 0, else fail(what, path).
void check_status(herr_t status, const std::string& what, const std::string& path);

/// Creates `path` (truncating) in the 1.10 format so SWMR writing can be started later.
Handle create_file(const std::string& path);
/// Opens an existing file written by create_file() for appending (a restart): clears
/// the "open for write" marks a killed writer left (see recovery.hpp), in the 1.10 format.
Handle open_file_for_resume(const std::string& path);
/// Creates group `name` in `loc`.
Handle create_group(hid_t loc, const char* name, const std::string& path);
/// Writes a scalar fixed-length string attribute on `obj`.
void write_string_attribute(hid_t obj, const char* name, const std::string& value,
                            const std::string& path);
/// Writes a 1-D attribute of `count` elements of memory type `mem_type` and file
/// type `file_type` on `obj`.
void write_array_attribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type,
                           const void* values, hsize_t count, const std::string& path);

/// A dataset that grows along its first dimension; the other dimensions are fixed.
class AppendableDataset {
 public:
  AppendableDataset() = default;
  /// Creates `name` in `loc` with shape [0, tail...] (first dimension unlimited), chunks
  /// of `chunk` (same rank), a chunk cache of `cache_bytes`, and "unit"/"doc" attributes;
  /// `compression` 1-9: shuffle + deflate at that level (0: no filter).
  AppendableDataset(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                    std::vector<hsize_t> tail, const std::vector<hsize_t>& chunk,
                    std::size_t cache_bytes, const std::string& unit, const std::string& doc,
                    const std::string& path, int compression = 0);

  /// Opens the existing dataset `name` in `loc` and cuts it to its first `keep_rows`
  /// rows (IoError if it has fewer); appends then continue after them.
  static AppendableDataset open_existing(hid_t loc, const std::string& name, hid_t mem_type,
                                         std::vector<hsize_t> tail, std::size_t cache_bytes,
                                         hsize_t keep_rows, const std::string& path);
  /// Rows in the file now (the extent of the first dimension).
  [[nodiscard]] static hsize_t extent_of(hid_t loc, const std::string& name,
                                         const std::string& path);
  /// Reads rows [start, start + rows) into `out` (rows * prod(tail) elements).
  void read(hsize_t start, hsize_t rows, void* out, const std::string& path) const;
  /// Extends by `rows` rows and writes them from `data` (rows * prod(tail) elements of the
  /// memory type). Does nothing for zero rows.
  void append(const void* data, hsize_t rows, const std::string& path);
  /// Rows written so far.
  [[nodiscard]] hsize_t rows() const { return rows_; }
  /// Full HDF5 path of the dataset, e.g. "/particles/position".
  [[nodiscard]] const std::string& name() const { return name_; }
  /// Closes the dataset; fails with IoError naming `path` if HDF5 reports an error.
  void close(const std::string& path);

 private:
  Handle dataset_;
  hid_t mem_type_ = H5I_INVALID_HID;
  std::vector<hsize_t> tail_;
  hsize_t rows_ = 0;
  std::string name_;
};

/// Whether `name` is usable as a file stem or dataset name: non-empty, only letters,
/// digits and "_-.+", not starting with ".". Keeps HDF5 paths and the XDMF
/// "file.h5:/group/name" references unambiguous without any escaping.
bool is_valid_name(std::string_view name);

/// Appends every piece to `out` without building temporaries (the XDMF text is rebuilt
/// each frame and grows with the number of frames).
template <class... Pieces>
void append(std::string& out, const Pieces&... pieces) {
  ((out += pieces), ...);
}

/// Shortest decimal text that reads back as exactly `value`.
std::string format_double(double value);

/// Replaces `path` by a file holding `text` so that a reader sees either the old or the
/// new file, never a partial one: writes "<path>.tmp" in the same folder, fsyncs it and
/// renames it over `path`. Throws IoError naming the path.
void write_file_atomically(const std::string& path, std::string_view text);

/// The same in two stages, for a file that must change at one moment with another:
/// stage_file writes and fsyncs "<path>.tmp" (the slow part); commit_file renames it over
/// `path` (one system call); discard_file removes a staged file that is not to be
/// committed. Throw IoError naming the path (discard_file does not throw).
void stage_file(const std::string& path, std::string_view text);
void commit_file(const std::string& path);
void discard_file(const std::string& path) noexcept;

/// Joins folder and file name.
std::string join_path(const std::string& dir, const std::string& file);

}  // namespace wurster::io::detail
