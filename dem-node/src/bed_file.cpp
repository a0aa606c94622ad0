#include "wurster/dem/bed_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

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

// True if `rows` rows of `row_bytes` bytes fit in the file that holds `obj`. A file can declare
// any extent (HDF5 reads chunks never written as fill values), so this is checked before
// allocating for the rows: else a few bytes of file end in bad_alloc or the OOM killer
// instead of an error naming the dataset (found by fuzz/fuzz_bed.cpp). Our writers do not
// compress, so every value of a real bed file is stored in it.
bool fits_in_file(hid_t obj, hsize_t rows, std::size_t row_bytes) {
  Handle file(H5Iget_file_id(obj), H5Fclose);
  hsize_t size = 0;
  if (file.id < 0 || H5Fget_filesize(file.id, &size) < 0) return false;
  return rows <= size / row_bytes;
}

// Extent of dimension 0 and the rank of a dataset.
std::array<hsize_t, 2> extent(const std::string& path, hid_t ds, const std::string& name,
                              int rank) {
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
  if (first > dims[0] || count > dims[0] - first) {
    fail(path, name + ": has " + std::to_string(dims[0]) + " rows, the frame needs " +
                   std::to_string(count) + " rows from row " + std::to_string(first));
  }
  const hsize_t width = rank == 2 ? 3 : 1;
  if (!fits_in_file(file, count, width * sizeof(T))) {
    fail(path, name + ": " + std::to_string(count) + " rows do not fit in the file");
  }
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
  bed.step =
      read_rows<std::uint64_t>(path, file.id, "/frames/step", H5T_NATIVE_UINT64, 1, last, 1)[0];
  const auto offset =
      read_rows<std::uint64_t>(path, file.id, "/frames/offset", H5T_NATIVE_UINT64, 1, last, 1)[0];
  const auto count =
      read_rows<std::uint64_t>(path, file.id, "/frames/count", H5T_NATIVE_UINT64, 1, last, 1)[0];
  bed.id =
      read_rows<std::uint64_t>(path, file.id, "/particles/id", H5T_NATIVE_UINT64, 1, offset, count);
  bed.position =
      read_rows<double>(path, file.id, "/particles/position", H5T_NATIVE_DOUBLE, 2, offset, count);
  bed.velocity =
      read_rows<double>(path, file.id, "/particles/velocity", H5T_NATIVE_DOUBLE, 2, offset, count);
  bed.diameter =
      read_rows<double>(path, file.id, "/particles/diameter", H5T_NATIVE_DOUBLE, 1, offset, count);
  return bed;
}

// ---------------------------------------------------------------------------------------
// DEM state files (layout in bed_file.hpp).

namespace {

constexpr const char* kStateFormat = "wurster-dem-state";
constexpr int kStateVersion = 1;

[[noreturn]] void state_fail(const std::string& path, const std::string& what) {
  throw BedFileError("DEM state file " + path + ": " + what);
}

// Writes a dataset of `rows` x `width` values (width 1: rank 1).
void write_dataset(const std::string& path, hid_t group, const char* name, hid_t type,
                   std::size_t rows, std::size_t width, const void* data) {
  const std::array<hsize_t, 2> dims{rows, width};
  Handle space(H5Screate_simple(width == 1 ? 1 : 2, dims.data(), nullptr), H5Sclose);
  Handle ds(H5Dcreate2(group, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (space.id < 0 || ds.id < 0) state_fail(path, std::string("cannot create dataset ") + name);
  if (rows > 0 && H5Dwrite(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    state_fail(path, std::string("cannot write dataset ") + name);
  }
}

template <class T>
void write_attribute(const std::string& path, hid_t obj, const char* name, hid_t type,
                     const std::vector<T>& values) {
  const hsize_t dims = values.size();
  Handle space(H5Screate_simple(1, &dims, nullptr), H5Sclose);
  Handle a(H5Acreate2(obj, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.id < 0 || H5Awrite(a.id, type, values.data()) < 0) {
    state_fail(path, std::string("cannot write attribute ") + name);
  }
}

void write_string_attribute(const std::string& path, hid_t obj, const char* name,
                            const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.id, std::max<std::size_t>(1, value.size()));
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  std::string buf = value.empty() ? std::string(1, '\0') : value;
  if (a.id < 0 || H5Awrite(a.id, type.id, buf.data()) < 0) {
    state_fail(path, std::string("cannot write attribute ") + name);
  }
}

template <class T>
std::vector<T> read_attribute(const std::string& path, hid_t obj, const char* name, hid_t type,
                              std::size_t want) {
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (a.id < 0) state_fail(path, std::string("no attribute ") + name);
  Handle space(H5Aget_space(a.id), H5Sclose);
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.id));
  if (n != want) {
    state_fail(path, std::string("attribute ") + name + " has " + std::to_string(n) +
                         " values, expected " + std::to_string(want));
  }
  std::vector<T> out(n);
  if (H5Aread(a.id, type, out.data()) < 0) state_fail(path, std::string("cannot read ") + name);
  return out;
}

std::string read_string_attribute(const std::string& path, hid_t obj, const char* name) {
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (a.id < 0) state_fail(path, std::string("no attribute ") + name);
  Handle type(H5Aget_type(a.id), H5Tclose);
  Handle space(H5Aget_space(a.id), H5Sclose);
  // One fixed-length string: H5Aread writes every element, so a list of strings would
  // overrun the buffer sized for one (found by fuzz/fuzz_bed.cpp).
  if (H5Tget_class(type.id) != H5T_STRING || H5Tis_variable_str(type.id) != 0 ||
      H5Sget_simple_extent_npoints(space.id) != 1) {
    state_fail(path, std::string("attribute ") + name + " is not one fixed-length string");
  }
  const std::size_t size = H5Tget_size(type.id);
  std::string buf(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.id, size);
  if (H5Aread(a.id, mem.id, buf.data()) < 0) state_fail(path, std::string("cannot read ") + name);
  return std::string(buf.c_str());
}

// All rows of a dataset of `width` columns (1: rank 1), checked against `rows`.
template <class T>
std::vector<T> read_dataset(const std::string& path, hid_t group, const std::string& name,
                            hid_t type, std::size_t width, std::size_t rows) {
  Handle ds(H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.id < 0) state_fail(path, "no dataset " + name);
  Handle space(H5Dget_space(ds.id), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.id);
  std::array<hsize_t, 2> dims{0, 0};
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  if (rank != (width == 1 ? 1 : 2) || (width > 1 && dims[1] != width) || dims[0] != rows) {
    state_fail(path, name + ": expected " + std::to_string(rows) + " x " + std::to_string(width) +
                         " values");
  }
  if (!fits_in_file(ds.id, rows, width * sizeof(T))) {
    state_fail(path, name + ": " + std::to_string(rows) + " rows do not fit in the file");
  }
  std::vector<T> out(rows * width);
  if (rows > 0 && H5Dread(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    state_fail(path, name + ": read failed");
  }
  return out;
}

std::vector<Eigen::Vector3d> to_vectors(const std::vector<double>& flat) {
  std::vector<Eigen::Vector3d> v(flat.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = Eigen::Vector3d(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  }
  return v;
}

std::size_t rows_of(const std::string& path, hid_t group, const char* name) {
  Handle ds(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
  if (ds.id < 0) state_fail(path, std::string("no dataset ") + name);
  Handle space(H5Dget_space(ds.id), H5Sclose);
  std::array<hsize_t, 2> dims{0, 0};
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return static_cast<std::size_t>(dims[0]);
}

void fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) {
    throw BedFileError("DEM state file " + path +
                       ": cannot open for fsync: " + std::strerror(errno));
  }
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0 && !directory) {
    throw BedFileError("DEM state file " + path + ": fsync failed: " + std::strerror(errno));
  }
}

}  // namespace

bool is_state_file(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_metadata_read_attempts(fapl.id, 4);
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl.id), H5Fclose);
  if (file.id < 0) {
    throw BedFileError(path + ": cannot open as HDF5 (missing, or not a bed file)");
  }
  return H5Lexists(file.id, "/dem_state", H5P_DEFAULT) > 0;
}

void write_state_file(const std::string& path, const DemState& st) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::size_t n = st.id.size();
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    {
      Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
      if (file.id < 0) state_fail(path, "cannot create " + tmp);
      Handle g(H5Gcreate2(file.id, "/dem_state", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      write_string_attribute(path, g.id, "format", kStateFormat);
      write_attribute<int>(path, g.id, "version", H5T_NATIVE_INT, {kStateVersion});
      write_attribute<double>(path, g.id, "time", H5T_NATIVE_DOUBLE, {st.time});
      write_attribute<std::uint64_t>(path, g.id, "step", H5T_NATIVE_UINT64, {st.step});
      write_attribute<std::uint64_t>(path, g.id, "builds", H5T_NATIVE_UINT64, {st.builds});
      std::string names;
      for (const auto& w : st.wall_names) {
        names += (names.empty() ? "" : "\n") + w;
      }
      write_string_attribute(path, g.id, "wall_names", names);
      write_attribute<int>(path, g.id, "wall_count", H5T_NATIVE_INT,
                           {static_cast<int>(st.wall_names.size())});
      auto mat = [](const Material& m) {
        return std::vector<double>{m.youngs_modulus, m.poisson_ratio, m.rigid ? 1.0 : 0.0};
      };
      auto coef = [](const PairCoefficients& c) {
        return std::vector<double>{c.restitution, c.friction, c.rolling_friction};
      };
      write_attribute<double>(path, g.id, "particle_material", H5T_NATIVE_DOUBLE, mat(st.particle));
      write_attribute<double>(path, g.id, "wall_material", H5T_NATIVE_DOUBLE, mat(st.wall));
      write_attribute<double>(path, g.id, "particle_particle", H5T_NATIVE_DOUBLE,
                              coef(st.particle_particle));
      write_attribute<double>(path, g.id, "particle_wall", H5T_NATIVE_DOUBLE,
                              coef(st.particle_wall));
      write_attribute<int>(
          path, g.id, "models", H5T_NATIVE_INT,
          {static_cast<int>(st.models.normal), static_cast<int>(st.models.damping),
           static_cast<int>(st.models.tangential), static_cast<int>(st.models.rolling)});
      Handle gp(H5Gcreate2(g.id, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      write_dataset(path, gp.id, "id", H5T_NATIVE_UINT64, n, 1, st.id.data());
      write_dataset(path, gp.id, "position", H5T_NATIVE_DOUBLE, n, 3, st.position.data());
      write_dataset(path, gp.id, "velocity", H5T_NATIVE_DOUBLE, n, 3, st.velocity.data());
      write_dataset(path, gp.id, "angular_velocity", H5T_NATIVE_DOUBLE, n, 3,
                    st.angular_velocity.data());
      write_dataset(path, gp.id, "diameter", H5T_NATIVE_DOUBLE, n, 1, st.diameter.data());
      write_dataset(path, gp.id, "density", H5T_NATIVE_DOUBLE, n, 1, st.density.data());
      const std::size_t nf = st.force.empty() ? 0 : n;
      write_dataset(path, gp.id, "force", H5T_NATIVE_DOUBLE, nf, 3, st.force.data());
      write_dataset(path, gp.id, "torque", H5T_NATIVE_DOUBLE, nf, 3, st.torque.data());
      write_dataset(path, gp.id, "wall_force", H5T_NATIVE_DOUBLE, nf, 3, st.wall_force.data());
      write_dataset(path, gp.id, "position_at_build", H5T_NATIVE_DOUBLE,
                    st.position_at_build.size(), 3, st.position_at_build.data());
      write_dataset(path, gp.id, "half_skin", H5T_NATIVE_DOUBLE, st.half_skin.size(), 1,
                    st.half_skin.data());
      const std::size_t m = st.pairs.size();
      std::vector<std::uint64_t> pid(2 * m);
      std::vector<double> ps(3 * m), pr(3 * m);
      for (std::size_t k = 0; k < m; ++k) {
        pid[2 * k] = st.pairs[k].id_a;
        pid[2 * k + 1] = st.pairs[k].id_b;
        for (int a = 0; a < 3; ++a) {
          ps[3 * k + static_cast<std::size_t>(a)] = st.pairs[k].shear[a];
          pr[3 * k + static_cast<std::size_t>(a)] = st.pairs[k].rolling[a];
        }
      }
      Handle gc(H5Gcreate2(g.id, "pair_contacts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      write_dataset(path, gc.id, "id", H5T_NATIVE_UINT64, m, 2, pid.data());
      write_dataset(path, gc.id, "shear", H5T_NATIVE_DOUBLE, m, 3, ps.data());
      write_dataset(path, gc.id, "rolling", H5T_NATIVE_DOUBLE, m, 3, pr.data());
      const std::size_t k_w = st.walls.size();
      std::vector<std::uint64_t> wid(k_w);
      std::vector<int> wall(k_w), part(k_w);
      std::vector<double> ws(3 * k_w), wr(3 * k_w);
      for (std::size_t k = 0; k < k_w; ++k) {
        wid[k] = st.walls[k].id;
        wall[k] = st.walls[k].wall;
        part[k] = st.walls[k].part;
        for (int a = 0; a < 3; ++a) {
          ws[3 * k + static_cast<std::size_t>(a)] = st.walls[k].shear[a];
          wr[3 * k + static_cast<std::size_t>(a)] = st.walls[k].rolling[a];
        }
      }
      Handle gw(H5Gcreate2(g.id, "wall_contacts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      write_dataset(path, gw.id, "id", H5T_NATIVE_UINT64, k_w, 1, wid.data());
      write_dataset(path, gw.id, "wall", H5T_NATIVE_INT, k_w, 1, wall.data());
      write_dataset(path, gw.id, "part", H5T_NATIVE_INT, k_w, 1, part.data());
      write_dataset(path, gw.id, "shear", H5T_NATIVE_DOUBLE, k_w, 3, ws.data());
      write_dataset(path, gw.id, "rolling", H5T_NATIVE_DOUBLE, k_w, 3, wr.data());
      if (H5Fflush(file.id, H5F_SCOPE_GLOBAL) < 0) state_fail(path, "flush failed");
    }
    // Atomic replacement: the data reach the disk before the name points to them, so a
    // crash leaves either the old file or the complete new one.
    fsync_path(tmp, false);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      state_fail(path, "cannot rename " + tmp + ": " + std::strerror(errno));
    }
    const auto dir = std::filesystem::absolute(path).parent_path();
    fsync_path(dir.string(), true);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

namespace {
// half_skin (per-particle skins of the last build) came after version 1's other datasets:
// absent or [0] for a uniform skin, else [n].
std::vector<double> read_half_skin(const std::string& path, hid_t particles, std::size_t n) {
  const std::size_t nh = H5Lexists(particles, "half_skin", H5P_DEFAULT) > 0
                             ? rows_of(path, particles, "half_skin")
                             : 0;
  if (nh != 0 && nh != n) {
    state_fail(path, "half_skin: expected 0 or " + std::to_string(n) + " rows");
  }
  return nh > 0 ? read_dataset<double>(path, particles, "half_skin", H5T_NATIVE_DOUBLE, 1, nh)
                : std::vector<double>{};
}

// The four contact sub-models of a state file, checked to be registered in this build.
ContactModels read_models(const std::string& path, hid_t group) {
  ContactModels m;
  const auto models = read_attribute<int>(path, group, "models", H5T_NATIVE_INT, 4);
  m.normal = static_cast<NormalModel>(models[0]);
  m.damping = static_cast<DampingModel>(models[1]);
  m.tangential = static_cast<TangentialModel>(models[2]);
  m.rolling = static_cast<RollingModel>(models[3]);
  if (!are_registered(m)) {
    state_fail(path, "attribute models = {" + std::to_string(models[0]) + ", " +
                         std::to_string(models[1]) + ", " + std::to_string(models[2]) + ", " +
                         std::to_string(models[3]) +
                         "} holds a contact sub-model id this build does not register "
                         "(libs/contact_models/include/wurster/dem/contact_model_list.hpp)");
  }
  return m;
}

}  // namespace

DemState read_state_file(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.id < 0) state_fail(path, "cannot open as HDF5 (missing or damaged)");
  if (H5Lexists(file.id, "/dem_state", H5P_DEFAULT) <= 0) {
    state_fail(path,
               "no /dem_state group (a particles.h5 holds positions and velocities "
               "only: read it with read_last_frame)");
  }
  Handle g(H5Gopen2(file.id, "/dem_state", H5P_DEFAULT), H5Gclose);
  if (read_string_attribute(path, g.id, "format") != kStateFormat) {
    state_fail(path, std::string("format is not ") + kStateFormat);
  }
  const int version = read_attribute<int>(path, g.id, "version", H5T_NATIVE_INT, 1)[0];
  if (version != kStateVersion) {
    state_fail(path, "version " + std::to_string(version) + ", this dem-node reads version " +
                         std::to_string(kStateVersion));
  }
  DemState st;
  st.time = read_attribute<double>(path, g.id, "time", H5T_NATIVE_DOUBLE, 1)[0];
  st.step = read_attribute<std::uint64_t>(path, g.id, "step", H5T_NATIVE_UINT64, 1)[0];
  // builds and position_at_build came later in version 1: without them the list is
  // rebuilt at the restored positions (a continuous, not a bitwise, restart).
  if (H5Aexists(g.id, "builds") > 0) {
    st.builds = read_attribute<std::uint64_t>(path, g.id, "builds", H5T_NATIVE_UINT64, 1)[0];
  }
  const int walls = read_attribute<int>(path, g.id, "wall_count", H5T_NATIVE_INT, 1)[0];
  const std::string names = read_string_attribute(path, g.id, "wall_names");
  // wall_names holds wall_count names, '\n'-separated (none: ""). A count that the names do
  // not back made the loop below push up to 2^31 names (found by fuzz/fuzz_bed.cpp).
  const auto given = static_cast<long long>(std::count(names.begin(), names.end(), '\n')) + 1;
  if (walls < 0 || (walls > 0 && walls != given) || (walls == 0 && !names.empty())) {
    state_fail(path, "wall_count " + std::to_string(walls) + " does not match wall_names ('" +
                         names.substr(0, 80) + "', " + std::to_string(given) + " name(s))");
  }
  std::size_t start = 0;
  for (int k = 0; k < walls; ++k) {
    const std::size_t end = names.find('\n', start);
    st.wall_names.push_back(names.substr(start, end == std::string::npos ? end : end - start));
    start = end == std::string::npos ? names.size() : end + 1;
  }
  auto mat = [&](const char* name) {
    const auto v = read_attribute<double>(path, g.id, name, H5T_NATIVE_DOUBLE, 3);
    return Material{v[0], v[1], v[2] != 0.0};
  };
  auto coef = [&](const char* name) {
    const auto v = read_attribute<double>(path, g.id, name, H5T_NATIVE_DOUBLE, 3);
    return PairCoefficients{v[0], v[1], v[2]};
  };
  st.particle = mat("particle_material");
  st.wall = mat("wall_material");
  st.particle_particle = coef("particle_particle");
  st.particle_wall = coef("particle_wall");
  st.models = read_models(path, g.id);
  Handle gp(H5Gopen2(g.id, "particles", H5P_DEFAULT), H5Gclose);
  if (gp.id < 0) state_fail(path, "no group /dem_state/particles");
  const std::size_t n = rows_of(path, gp.id, "id");
  st.id = read_dataset<std::uint64_t>(path, gp.id, "id", H5T_NATIVE_UINT64, 1, n);
  st.position = to_vectors(read_dataset<double>(path, gp.id, "position", H5T_NATIVE_DOUBLE, 3, n));
  st.velocity = to_vectors(read_dataset<double>(path, gp.id, "velocity", H5T_NATIVE_DOUBLE, 3, n));
  st.angular_velocity =
      to_vectors(read_dataset<double>(path, gp.id, "angular_velocity", H5T_NATIVE_DOUBLE, 3, n));
  st.diameter = read_dataset<double>(path, gp.id, "diameter", H5T_NATIVE_DOUBLE, 1, n);
  st.density = read_dataset<double>(path, gp.id, "density", H5T_NATIVE_DOUBLE, 1, n);
  const std::size_t nf = rows_of(path, gp.id, "force");
  if (nf != 0 && nf != n) state_fail(path, "force: expected 0 or " + std::to_string(n) + " rows");
  st.force = to_vectors(read_dataset<double>(path, gp.id, "force", H5T_NATIVE_DOUBLE, 3, nf));
  st.torque = to_vectors(read_dataset<double>(path, gp.id, "torque", H5T_NATIVE_DOUBLE, 3, nf));
  st.wall_force =
      to_vectors(read_dataset<double>(path, gp.id, "wall_force", H5T_NATIVE_DOUBLE, 3, nf));
  const std::size_t nb = H5Lexists(gp.id, "position_at_build", H5P_DEFAULT) > 0
                             ? rows_of(path, gp.id, "position_at_build")
                             : 0;
  if (nb != 0 && nb != n) {
    state_fail(path, "position_at_build: expected 0 or " + std::to_string(n) + " rows");
  }
  if (nb > 0) {
    st.position_at_build = to_vectors(
        read_dataset<double>(path, gp.id, "position_at_build", H5T_NATIVE_DOUBLE, 3, nb));
  }
  st.half_skin = read_half_skin(path, gp.id, n);
  Handle gc(H5Gopen2(g.id, "pair_contacts", H5P_DEFAULT), H5Gclose);
  if (gc.id < 0) state_fail(path, "no group /dem_state/pair_contacts");
  const std::size_t m = rows_of(path, gc.id, "id");
  const auto pid = read_dataset<std::uint64_t>(path, gc.id, "id", H5T_NATIVE_UINT64, 2, m);
  const auto ps = to_vectors(read_dataset<double>(path, gc.id, "shear", H5T_NATIVE_DOUBLE, 3, m));
  const auto pr = to_vectors(read_dataset<double>(path, gc.id, "rolling", H5T_NATIVE_DOUBLE, 3, m));
  st.pairs.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    st.pairs[k] = PairSpring{pid[2 * k], pid[2 * k + 1], ps[k], pr[k]};
  }
  Handle gw(H5Gopen2(g.id, "wall_contacts", H5P_DEFAULT), H5Gclose);
  if (gw.id < 0) state_fail(path, "no group /dem_state/wall_contacts");
  const std::size_t kw = rows_of(path, gw.id, "id");
  const auto wid = read_dataset<std::uint64_t>(path, gw.id, "id", H5T_NATIVE_UINT64, 1, kw);
  const auto wall = read_dataset<int>(path, gw.id, "wall", H5T_NATIVE_INT, 1, kw);
  const auto part = read_dataset<int>(path, gw.id, "part", H5T_NATIVE_INT, 1, kw);
  const auto ws = to_vectors(read_dataset<double>(path, gw.id, "shear", H5T_NATIVE_DOUBLE, 3, kw));
  const auto wr =
      to_vectors(read_dataset<double>(path, gw.id, "rolling", H5T_NATIVE_DOUBLE, 3, kw));
  st.walls.resize(kw);
  for (std::size_t k = 0; k < kw; ++k) {
    if (wall[k] < 0 || wall[k] >= walls) {
      state_fail(path, "wall_contacts/wall: index " + std::to_string(wall[k]) + " of " +
                           std::to_string(walls) + " walls");
    }
    st.walls[k] = WallSpring{wid[k], wall[k], part[k], ws[k], wr[k]};
  }
  return st;
}

void save_bed_file(const std::string& path, const DemSolver& solver, std::uint64_t step) {
  DemState st = solver.state();
  st.step = step;
  write_state_file(path, st);
}

std::uint64_t load_bed_file(const std::string& path, DemSolver& solver) {
  const DemState st = read_state_file(path);
  try {
    solver.restore(st);
  } catch (const std::invalid_argument& e) {
    state_fail(path, e.what());
  }
  return st.step;
}

}  // namespace wurster::dem
