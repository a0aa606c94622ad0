#include "wurster/dem/bed_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>

namespace wurster::dem {

namespace {

// Closes an HDF5 handle on scope exit.
struct Handle {
  hid_t id = H5I_INVALID_HID;
  herr_t (*close)(hid_t) = nullptr;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id >= 0 && close != nullptr) close(id);
  }
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw BedFileError("dem.insertion.bed_file.path: " + path + ": " + what);
}

// Extent of dimension 0 and the rank of a dataset.
std::array<hsize_t, 2> extent(const std::string& path, hid_t ds, const std::string& name, int rank) {
  Handle space(H5Dget_space(ds), H5Sclose);
  if (space.id < 0) fail(path, name + ": no dataspace");
  if (H5Sget_simple_extent_ndims(space.id) != rank) {
    fail(path, name + ": expected rank " + std::to_string(rank));
  }
  std::array<hsize_t, 2> dims{0, 0};
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return dims;
}

// Rows [first, first + count) of a dataset of rank 1 ([R]) or 2 ([R x 3]).
template <class T>
std::vector<T> read_rows(const std::string& path, hid_t file, const std::string& name, hid_t type,
                         int rank, hsize_t first, hsize_t count) {
  Handle ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.id < 0) fail(path, "no dataset " + name);
  const auto dims = extent(path, ds.id, name, rank);
  if (rank == 2 && dims[1] != 3) fail(path, name + ": expected 3 columns");
  if (first + count > dims[0]) {
    fail(path, name + ": has " + std::to_string(dims[0]) + " rows, the frame needs rows up to " +
                   std::to_string(first + count));
  }
  const hsize_t width = rank == 2 ? 3 : 1;
  std::vector<T> out(static_cast<std::size_t>(count * width));
  if (count == 0) return out;
  Handle space(H5Dget_space(ds.id), H5Sclose);
  const std::array<hsize_t, 2> start{first, 0}, size{count, width};
  H5Sselect_hyperslab(space.id, H5S_SELECT_SET, start.data(), nullptr, size.data(), nullptr);
  Handle mem(H5Screate_simple(rank, size.data(), nullptr), H5Sclose);
  if (H5Dread(ds.id, type, mem.id, space.id, H5P_DEFAULT, out.data()) < 0) {
    fail(path, name + ": read failed");
  }
  return out;
}

}  // namespace

Bed read_last_frame(const std::string& path) {
  // Errors are reported by the exceptions here, not by HDF5's stack printout.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // A damaged file would otherwise be retried for hours (particle_writer.hpp).
  H5Pset_metadata_read_attempts(fapl.id, 4);
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.id), H5Fclose);
  if (file.id < 0) fail(path, "cannot open as HDF5 (missing, or not a particles.h5)");
  hsize_t frames = ~hsize_t{0};
  for (const char* name : {"/frames/time", "/frames/step", "/frames/offset", "/frames/count"}) {
    Handle ds(H5Dopen2(file.id, name, H5P_DEFAULT), H5Dclose);
    if (ds.id < 0) fail(path, std::string("no dataset ") + name);
    frames = std::min(frames, extent(path, ds.id, name, 1)[0]);
  }
  if (frames == 0) fail(path, "has no complete frame");
  const hsize_t last = frames - 1;
  Bed bed;
  bed.time = read_rows<double>(path, file.id, "/frames/time", H5T_NATIVE_DOUBLE, 1, last, 1)[0];
  bed.step = read_rows<std::uint64_t>(path, file.id, "/frames/step", H5T_NATIVE_UINT64, 1, last, 1)[0];
  const auto offset =
      read_rows<std::uint64_t>(path, file.id, "/frames/offset", H5T_NATIVE_UINT64, 1, last, 1)[0];
  const auto count =
      read_rows<std::uint64_t>(path, file.id, "/frames/count", H5T_NATIVE_UINT64, 1, last, 1)[0];
  bed.id = read_rows<std::uint64_t>(path, file.id, "/particles/id", H5T_NATIVE_UINT64, 1, offset, count);
  bed.position = read_rows<double>(path, file.id, "/particles/position", H5T_NATIVE_DOUBLE, 2, offset, count);
  bed.velocity = read_rows<double>(path, file.id, "/particles/velocity", H5T_NATIVE_DOUBLE, 2, offset, count);
  bed.diameter = read_rows<double>(path, file.id, "/particles/diameter", H5T_NATIVE_DOUBLE, 1, offset, count);
  return bed;
}

}  // namespace wurster::dem
