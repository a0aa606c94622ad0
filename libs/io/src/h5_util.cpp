#include "h5_util.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <filesystem>
#include <system_error>

#include "wurster/io/io_error.hpp"

namespace wurster::io::detail {
namespace {

// The smallest page the operating system's page cache uses, hence the unit a SIGKILL
// cannot split within a write().
constexpr hsize_t kPageBytes = 4096;

// Collects the descriptions of an HDF5 error stack, innermost (the root cause) first.
herr_t collect_error(unsigned /*n*/, const H5E_error2_t* err, void* client) {
  auto* messages = static_cast<std::vector<std::string>*>(client);
  if (err->desc != nullptr && messages->size() < 4) {
    messages->emplace_back(err->desc);
  }
  return 0;
}

std::string take_error_stack() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &messages);
  H5Eclear2(H5E_DEFAULT);
  std::string text;
  for (const std::string& m : messages) {
    if (!text.empty()) {
      text += "; ";
    }
    text += m;
  }
  // Some HDF5 messages embed ctime() output with its newline; keep the message one line.
  for (char& c : text) {
    if (c == '\n') {
      c = ' ';
    }
  }
  return text;
}

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

[[noreturn]] void fail_errno(const std::string& what, const std::string& path, int err) {
  throw IoError(what + " '" + path + "': " + errno_text(err));
}

// Closes and removes a half-written temporary file, then reports why.
[[noreturn]] void abandon(int fd, const std::string& tmp, const char* what) {
  const int err = errno;
  ::close(fd);
  ::unlink(tmp.c_str());
  fail_errno(what, tmp, err);
}

}  // namespace

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

void fail(const std::string& what, const std::string& path) {
  const std::string stack = take_error_stack();
  throw IoError(what + " '" + path + "'" + (stack.empty() ? std::string() : ": " + stack));
}

hid_t check_id(hid_t id, const std::string& what, const std::string& path) {
  if (id < 0) {
    fail(what, path);
  }
  return id;
}

void check_status(herr_t status, const std::string& what, const std::string& path) {
  if (status < 0) {
    fail(what, path);
  }
}

Handle create_file(const std::string& path) {
  Handle fapl(check_id(H5Pcreate(H5P_FILE_ACCESS), "cannot create file access list for", path),
              H5Pclose);
  // SWMR writing needs the 1.10 file format (check-summed metadata, extensible-array
  // chunk indexes); see the crash-safety note in particle_writer.hpp.
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
               "cannot select the HDF5 1.10 format for", path);
  Handle fcpl(check_id(H5Pcreate(H5P_FILE_CREATE), "cannot create file creation list for", path),
              H5Pclose);
  // Paged allocation with 4 KiB pages: every metadata block smaller than a page lies
  // inside one page. write() into the page cache is cut short by SIGKILL only between
  // pages, so such a block is never left half old, half new, which would fail its
  // checksum and make the data it indexes unreadable (seen without this: a chunk index
  // block straddling offset 4096, torn by the kill).
  check_status(H5Pset_file_space_strategy(fcpl.get(), H5F_FSPACE_STRATEGY_PAGE, 0, 1),
               "cannot select paged file space for", path);
  check_status(H5Pset_file_space_page_size(fcpl.get(), kPageBytes),
               "cannot set the file space page size for", path);
  return Handle(check_id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()),
                         "cannot create HDF5 file", path),
                H5Fclose);
}

Handle open_file_for_resume(const std::string& path) {
  Handle fapl(check_id(H5Pcreate(H5P_FILE_ACCESS), "cannot create file access list for", path),
              H5Pclose);
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
               "cannot select the HDF5 1.10 format for", path);
  // The property h5clear -s sets (see recovery.cpp): a killed writer's mark is cleared.
  hbool_t clear = true;
  if (H5Pexist(fapl.get(), "clear_status_flags") > 0) {
    check_status(H5Pset(fapl.get(), "clear_status_flags", &clear),
                 "cannot request clearing write flags of", path);
  }
  return Handle(check_id(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()),
                         "cannot open for appending (restart)", path),
                H5Fclose);
}

Handle create_group(hid_t loc, const char* name, const std::string& path) {
  return Handle(check_id(H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         std::string("cannot create group ") + name + " in", path),
                H5Gclose);
}

void write_string_attribute(hid_t obj, const char* name, const std::string& value,
                            const std::string& path) {
  const std::string what = std::string("cannot write attribute \"") + name + "\" in";
  Handle type(check_id(H5Tcopy(H5T_C_S1), what, path), H5Tclose);
  // Fixed-length, NUL-terminated: the simplest string type every HDF5 reader decodes.
  check_status(H5Tset_size(type.get(), value.size() + 1), what, path);
  check_status(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), what, path);
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), what, path);
  Handle space(check_id(H5Screate(H5S_SCALAR), what, path), H5Sclose);
  Handle attr(check_id(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                       what, path),
              H5Aclose);
  check_status(H5Awrite(attr.get(), type.get(), value.c_str()), what, path);
  check_status(attr.close(), what, path);
}

void write_array_attribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type,
                           const void* values, hsize_t count, const std::string& path) {
  const std::string what = std::string("cannot write attribute \"") + name + "\" in";
  Handle space(check_id(H5Screate_simple(1, &count, nullptr), what, path), H5Sclose);
  Handle attr(
      check_id(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), what, path),
      H5Aclose);
  check_status(H5Awrite(attr.get(), mem_type, values), what, path);
  check_status(attr.close(), what, path);
}

AppendableDataset::AppendableDataset(hid_t loc, const std::string& name, hid_t file_type,
                                     hid_t mem_type, std::vector<hsize_t> tail,
                                     const std::vector<hsize_t>& chunk, std::size_t cache_bytes,
                                     const std::string& unit, const std::string& doc,
                                     const std::string& path, int compression)
    : mem_type_(mem_type), tail_(std::move(tail)), name_(name) {
  const std::string what = "cannot create dataset " + name_ + " in";
  const int rank = static_cast<int>(tail_.size() + 1);
  std::vector<hsize_t> dims{0};
  std::vector<hsize_t> max_dims{H5S_UNLIMITED};
  dims.insert(dims.end(), tail_.begin(), tail_.end());
  max_dims.insert(max_dims.end(), tail_.begin(), tail_.end());
  Handle space(check_id(H5Screate_simple(rank, dims.data(), max_dims.data()), what, path),
               H5Sclose);
  Handle dcpl(check_id(H5Pcreate(H5P_DATASET_CREATE), what, path), H5Pclose);
  check_status(H5Pset_chunk(dcpl.get(), rank, chunk.data()), what, path);
  if (compression > 0) {
    // Shuffle puts the bytes of equal significance together, which deflate packs better.
    check_status(H5Pset_shuffle(dcpl.get()), what, path);
    check_status(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(compression)), what, path);
  }
  Handle dapl(check_id(H5Pcreate(H5P_DATASET_ACCESS), what, path), H5Pclose);
  // A frame rarely starts on a chunk boundary, so its first and last chunks are written
  // in two parts. The default 1 MiB cache cannot hold a 1.5 MiB position chunk, which
  // would make HDF5 read back and rewrite it; a few chunks' worth keeps them in memory.
  // w0 = 1 evicts fully written chunks first. 521 slots (prime) keep the hash sparse.
  check_status(H5Pset_chunk_cache(dapl.get(), 521, cache_bytes, 1.0), what, path);
  dataset_ = Handle(check_id(H5Dcreate2(loc, name_.c_str(), file_type, space.get(), H5P_DEFAULT,
                                        dcpl.get(), dapl.get()),
                             what, path),
                    H5Dclose);
  write_string_attribute(dataset_.get(), "unit", unit, path);
  write_string_attribute(dataset_.get(), "doc", doc, path);
}

hsize_t AppendableDataset::extent_of(hid_t loc, const std::string& name, const std::string& path) {
  const std::string what = "cannot open dataset " + name + " in";
  Handle ds(check_id(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), what, path), H5Dclose);
  Handle space(check_id(H5Dget_space(ds.get()), what, path), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1) {
    fail(what, path);
  }
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  check_status(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), what, path);
  return dims[0];
}

AppendableDataset AppendableDataset::open_existing(hid_t loc, const std::string& name,
                                                   hid_t mem_type, std::vector<hsize_t> tail,
                                                   std::size_t cache_bytes, hsize_t keep_rows,
                                                   const std::string& path) {
  AppendableDataset d;
  d.mem_type_ = mem_type;
  d.tail_ = std::move(tail);
  d.name_ = name;
  const std::string what = "cannot reopen dataset " + name + " in";
  Handle dapl(check_id(H5Pcreate(H5P_DATASET_ACCESS), what, path), H5Pclose);
  check_status(H5Pset_chunk_cache(dapl.get(), 521, cache_bytes, 1.0), what, path);
  d.dataset_ = Handle(check_id(H5Dopen2(loc, name.c_str(), dapl.get()), what, path), H5Dclose);
  const hsize_t have = extent_of(loc, name, path);
  if (have < keep_rows) {
    throw IoError("cannot resume '" + path + "': " + name + " has " + std::to_string(have) +
                  " rows, the checkpoint needs " + std::to_string(keep_rows));
  }
  std::vector<hsize_t> dims{keep_rows};
  dims.insert(dims.end(), d.tail_.begin(), d.tail_.end());
  check_status(H5Dset_extent(d.dataset_.get(), dims.data()), "cannot cut " + name + " in", path);
  d.rows_ = keep_rows;
  return d;
}

void AppendableDataset::read(hsize_t start, hsize_t rows, void* out,
                             const std::string& path) const {
  if (rows == 0) {
    return;
  }
  const std::string what = "cannot read " + name_ + " in";
  std::vector<hsize_t> first{start};
  std::vector<hsize_t> count{rows};
  first.resize(tail_.size() + 1, 0);
  count.insert(count.end(), tail_.begin(), tail_.end());
  Handle file_space(check_id(H5Dget_space(dataset_.get()), what, path), H5Sclose);
  check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, first.data(), nullptr,
                                   count.data(), nullptr),
               what, path);
  Handle mem_space(
      check_id(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), what, path),
      H5Sclose);
  check_status(
      H5Dread(dataset_.get(), mem_type_, mem_space.get(), file_space.get(), H5P_DEFAULT, out), what,
      path);
}

void AppendableDataset::append(const void* data, hsize_t rows, const std::string& path) {
  if (rows == 0) {
    return;
  }
  const std::string what = "cannot append to " + name_ + " in";
  std::vector<hsize_t> dims{rows_ + rows};
  std::vector<hsize_t> start{rows_};
  std::vector<hsize_t> count{rows};
  dims.insert(dims.end(), tail_.begin(), tail_.end());
  start.resize(dims.size(), 0);
  count.insert(count.end(), tail_.begin(), tail_.end());
  const int rank = static_cast<int>(dims.size());
  check_status(H5Dset_extent(dataset_.get(), dims.data()), what, path);
  Handle file_space(check_id(H5Dget_space(dataset_.get()), what, path), H5Sclose);
  check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                   count.data(), nullptr),
               what, path);
  Handle mem_space(check_id(H5Screate_simple(rank, count.data(), nullptr), what, path), H5Sclose);
  check_status(
      H5Dwrite(dataset_.get(), mem_type_, mem_space.get(), file_space.get(), H5P_DEFAULT, data),
      what, path);
  rows_ += rows;
}

void AppendableDataset::close(const std::string& path) {
  if (!dataset_.valid()) {
    return;
  }
  check_status(dataset_.close(), "cannot close dataset " + name_ + " in", path);
}

bool is_valid_name(std::string_view name) {
  if (name.empty() || name.front() == '.') {
    return false;
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.' || c == '+';
    if (!ok) {
      return false;
    }
  }
  return true;
}

std::string format_double(double value) {
  std::array<char, 32> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), result.ptr);
}

void write_file_atomically(const std::string& path, std::string_view text) {
  stage_file(path, text);
  commit_file(path);
}

void stage_file(const std::string& path, std::string_view text) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    fail_errno("cannot create", tmp, errno);
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      abandon(fd, tmp, "cannot write");
    }
    done += static_cast<std::size_t>(n);
  }
  // Without the fsync a crash of the machine after the rename could leave an empty file
  // under the final name on some file systems.
  if (::fsync(fd) != 0) {
    abandon(fd, tmp, "cannot fsync");
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail_errno("cannot close", tmp, err);
  }
}

void commit_file(const std::string& path) {
  const std::string tmp = path + ".tmp";
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail_errno("cannot rename '" + tmp + "' to", path, err);
  }
  // The folder is not fsynced: after a power cut the rename may be lost, which leaves the
  // previous, still consistent .xmf, and the .h5 it describes is not fsynced either.
}

void discard_file(const std::string& path) noexcept { ::unlink((path + ".tmp").c_str()); }

std::string join_path(const std::string& dir, const std::string& file) {
  return (std::filesystem::path(dir) / file).string();
}

}  // namespace wurster::io::detail
