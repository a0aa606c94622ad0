// The only source that uses HDF5 (linked PRIVATE).
#include "wurster/analysis/run_reader.hpp"

#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "wurster/analysis/errors.hpp"

namespace wurster::analysis {
namespace {

// Rows read per block: 2^20 rows are 64 MiB of id, position, velocity and diameter.
constexpr std::uint64_t kBlockRows = std::uint64_t{1} << 20;

// Closes an HDF5 handle with the given function at scope exit.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) {
      close_(id_);
    }
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Silences the HDF5 error stack for the reader's lifetime (errors become exceptions).
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

bool exists(hid_t file, const char* name) {
  // Check the group first: H5Lexists on "a/b" fails if "a" is missing.
  const std::string n(name);
  const auto slash = n.find('/', 1);
  if (slash != std::string::npos && H5Lexists(file, n.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) {
    return false;
  }
  return H5Lexists(file, name, H5P_DEFAULT) > 0;
}

std::uint64_t extent(hid_t file, const std::string& path, const char* name) {
  Handle ds(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) {
    throw InputError(path + ": cannot open dataset " + name);
  }
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  hsize_t dims[2] = {0, 0};
  if (H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 1) {
    throw InputError(path + ": dataset " + std::string(name) + " has no extent");
  }
  return dims[0];
}

// Reads rows [first, first + rows) of a dataset with `width` values per row.
template <typename T>
void read_rows(hid_t file, const std::string& path, const char* name, hid_t mem_type,
               std::uint64_t first, std::uint64_t rows, std::uint64_t width, std::vector<T>& out) {
  Handle ds(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) {
    throw InputError(path + ": cannot open dataset " + name);
  }
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (rank < 1 || rank > 2 || (rank == 2 && dims[1] != width) || (rank == 1 && width != 1)) {
    throw InputError(path + ": dataset " + std::string(name) + " does not have " +
                     std::to_string(width) + " value(s) per row");
  }
  if (first + rows > dims[0]) {
    throw InputError(path + ": dataset " + std::string(name) + " has " + std::to_string(dims[0]) +
                     " rows; /frames points at row " + std::to_string(first + rows));
  }
  out.resize(static_cast<std::size_t>(rows * width));
  if (rows == 0) {
    return;
  }
  const hsize_t start[2] = {first, 0};
  const hsize_t count[2] = {rows, width};
  H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle mem(H5Screate_simple(rank, count, nullptr), H5Sclose);
  if (H5Dread(ds.get(), mem_type, mem.get(), space.get(), H5P_DEFAULT, out.data()) < 0) {
    throw InputError(path + ": cannot read dataset " + std::string(name));
  }
}

}  // namespace

RunInfo read_run(const std::string& path, const std::function<void(const FrameView&)>& on_frame,
                 std::uint64_t stride) {
  namespace fs = std::filesystem;
  RunInfo info;
  info.path = fs::is_directory(path) ? (fs::path(path) / "particles.h5").string() : path;
  if (!fs::exists(info.path)) {
    throw InputError(info.path + ": no such file (not a Wurster run directory?)");
  }
  stride = std::max<std::uint64_t>(stride, 1);

  QuietErrors quiet;
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // A damaged file fails after a few attempts rather than after hours of retries.
  H5Pset_metadata_read_attempts(fapl.get(), 3);
  hid_t fid = H5Fopen(info.path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.get());
  if (fid < 0) {
    fid = H5Fopen(info.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  if (fid < 0) {
    throw InputError(info.path + ": not a readable HDF5 file");
  }
  Handle file(fid, H5Fclose);

  for (const char* name : {"/frames/time", "/frames/offset", "/frames/count", "/particles/id",
                           "/particles/position"}) {
    if (!exists(file.get(), name)) {
      throw InputError(info.path + ": missing dataset " + std::string(name));
    }
  }
  info.has_velocity = exists(file.get(), "/particles/velocity");
  info.has_coating_mass = exists(file.get(), "/particles/coating_mass");
  const bool has_diameter = exists(file.get(), "/particles/diameter");
  std::uint64_t frames = extent(file.get(), info.path, "/frames/time");
  frames = std::min(frames, extent(file.get(), info.path, "/frames/offset"));
  frames = std::min(frames, extent(file.get(), info.path, "/frames/count"));
  info.frames = frames;

  std::vector<double> time;
  std::vector<std::uint64_t> offset;
  std::vector<std::uint64_t> count;
  read_rows(file.get(), info.path, "/frames/time", H5T_NATIVE_DOUBLE, 0, frames, 1, time);
  read_rows(file.get(), info.path, "/frames/offset", H5T_NATIVE_UINT64, 0, frames, 1, offset);
  read_rows(file.get(), info.path, "/frames/count", H5T_NATIVE_UINT64, 0, frames, 1, count);

  std::vector<std::uint64_t> id;
  std::vector<double> pos;
  std::vector<double> vel;
  std::vector<double> dia;
  std::vector<double> coat;
  std::uint64_t k = 0;
  while (k < frames) {
    // A block of frames k..e-1 (every stride-th), at most kBlockRows rows unless one frame
    // alone is larger.
    std::vector<std::uint64_t> members;
    const std::uint64_t first = offset[k];
    std::uint64_t last = first;
    std::uint64_t e = k;
    while (e < frames) {
      if (offset[e] < first) {
        throw InputError(info.path + ": /frames/offset is not ascending at frame " +
                         std::to_string(e));
      }
      const std::uint64_t end = offset[e] + count[e];
      if (!members.empty() && end - first > kBlockRows) {
        break;
      }
      members.push_back(e);
      last = std::max(last, end);
      e += stride;
      if (stride > 1 && end - first > kBlockRows) {
        break;
      }
    }
    const std::uint64_t rows = last - first;
    read_rows(file.get(), info.path, "/particles/id", H5T_NATIVE_UINT64, first, rows, 1, id);
    read_rows(file.get(), info.path, "/particles/position", H5T_NATIVE_DOUBLE, first, rows, 3, pos);
    if (info.has_velocity) {
      read_rows(file.get(), info.path, "/particles/velocity", H5T_NATIVE_DOUBLE, first, rows, 3,
                vel);
    }
    if (has_diameter) {
      read_rows(file.get(), info.path, "/particles/diameter", H5T_NATIVE_DOUBLE, first, rows, 1,
                dia);
    }
    if (info.has_coating_mass) {
      read_rows(file.get(), info.path, "/particles/coating_mass", H5T_NATIVE_DOUBLE, first, rows, 1,
                coat);
    }
    for (std::uint64_t f : members) {
      const auto r0 = static_cast<std::size_t>(offset[f] - first);
      const auto n = static_cast<std::size_t>(count[f]);
      FrameView view;
      view.time = time[f];
      view.id = std::span<const std::uint64_t>(id).subspan(r0, n);
      view.position = std::span<const double>(pos).subspan(3 * r0, 3 * n);
      if (info.has_velocity) {
        view.velocity = std::span<const double>(vel).subspan(3 * r0, 3 * n);
      }
      if (has_diameter) {
        view.diameter = std::span<const double>(dia).subspan(r0, n);
      }
      if (info.has_coating_mass) {
        view.coating_mass = std::span<const double>(coat).subspan(r0, n);
      }
      info.rows += n;
      on_frame(view);
    }
    k = e;
  }
  return info;
}

}  // namespace wurster::analysis
