#include "xdmf.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <numeric>
#include <stdexcept>
#include <system_error>

#include "h5_util.hpp"
#include "wurster/io/io_error.hpp"

namespace wurster::io::detail {
namespace {

hid_t file_type_of(const XdmfArray& a) {
  if (a.unsigned_integer) {
    return a.precision == 1 ? H5T_STD_U8LE : a.precision == 4 ? H5T_STD_U32LE : H5T_STD_U64LE;
  }
  return a.precision == 4 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
}

const char* number_type(const XdmfArray& a) { return a.unsigned_integer ? "UInt" : "Float"; }

// One <DataItem> naming a whole dataset of the index.
void append_item(std::string& out, const std::string& indent, const std::string& dims,
                 const XdmfArray& a, const std::string& index, const std::string& dataset) {
  append(out, indent, "<DataItem Dimensions=\"", dims, "\" NumberType=\"", number_type(a),
         "\" Precision=\"", std::to_string(a.precision), "\" Format=\"HDF\">", index, ":", dataset,
         "</DataItem>\n");
}

void append_attribute(std::string& out, const XdmfArray& a, const char* center,
                      const std::string& rows, const std::string& index,
                      const std::string& dataset) {
  const bool vector = a.components == 3;
  append(out, "        <Attribute Name=\"", a.name, "\" AttributeType=\"",
         vector ? "Vector" : "Scalar", "\" Center=\"", center, "\">\n");
  append_item(out, "          ", vector ? rows + " 3" : rows, a, index, dataset);
  out += "        </Attribute>\n";
}

const char* kHeader =
    "<?xml version=\"1.0\" ?>\n"
    "<Xdmf Version=\"3.0\">\n"
    "  <Domain>\n";
const char* kFooter =
    "    </Grid>\n"
    "  </Domain>\n"
    "</Xdmf>\n";

// A new HDF5 file for the index, at `tmp`.
Handle create_index_file(const std::string& tmp) {
  Handle fapl(check_id(H5Pcreate(H5P_FILE_ACCESS), "cannot create file access list for", tmp),
              H5Pclose);
  // Virtual datasets need the 1.10 format.
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
               "cannot select the HDF5 1.10 format for", tmp);
  return Handle(check_id(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                         "cannot create HDF5 file", tmp),
                H5Fclose);
}

Handle link_properties(const std::string& path) {
  Handle lcpl(check_id(H5Pcreate(H5P_LINK_CREATE), "cannot create link properties for", path),
              H5Pclose);
  check_status(H5Pset_create_intermediate_group(lcpl.get(), 1), "cannot create link properties for",
               path);
  return lcpl;
}

// Creates `name` in `loc` as a virtual dataset of shape `vdims` whose elements, in order,
// are the block start/count of `source` (shape `sdims`) in file `source_file` ("." for
// the index itself). A zero-element block gives an empty dataset without a mapping.
void add_virtual(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& vdims,
                 const std::string& source_file, const std::string& source,
                 const std::vector<hsize_t>& sdims, const std::vector<hsize_t>& start,
                 const std::vector<hsize_t>& count, const std::string& path) {
  const std::string what = "cannot create virtual dataset " + name + " in";
  Handle vspace(
      check_id(H5Screate_simple(static_cast<int>(vdims.size()), vdims.data(), nullptr), what, path),
      H5Sclose);
  Handle dcpl(check_id(H5Pcreate(H5P_DATASET_CREATE), what, path), H5Pclose);
  const hsize_t elements = std::accumulate(count.begin(), count.end(), hsize_t{1},
                                           [](hsize_t a, hsize_t b) { return a * b; });
  if (elements > 0) {
    Handle sspace(check_id(H5Screate_simple(static_cast<int>(sdims.size()), sdims.data(), nullptr),
                           what, path),
                  H5Sclose);
    check_status(H5Sselect_hyperslab(sspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                     count.data(), nullptr),
                 what, path);
    check_status(
        H5Pset_virtual(dcpl.get(), vspace.get(), source_file.c_str(), source.c_str(), sspace.get()),
        what, path);
  } else {
    check_status(H5Pset_layout(dcpl.get(), H5D_VIRTUAL), what, path);
  }
  const Handle lcpl = link_properties(path);
  Handle ds(check_id(H5Dcreate2(loc, name.c_str(), type, vspace.get(), lcpl.get(), dcpl.get(),
                                H5P_DEFAULT),
                     what, path),
            H5Dclose);
  check_status(ds.close(), what, path);
}

// A plain dataset holding `values` (memory type `mem_type`), shape `dims`.
void add_plain(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
               const std::vector<hsize_t>& dims, const void* values, const std::string& path) {
  const std::string what = "cannot create dataset " + name + " in";
  Handle space(
      check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), what, path),
      H5Sclose);
  const Handle lcpl = link_properties(path);
  Handle ds(check_id(H5Dcreate2(loc, name.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT,
                                H5P_DEFAULT),
                     what, path),
            H5Dclose);
  if (std::accumulate(dims.begin(), dims.end(), hsize_t{1},
                      [](hsize_t a, hsize_t b) { return a * b; }) > 0) {
    check_status(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), what, path);
  }
  check_status(ds.close(), what, path);
}

// Closes the index at <final>.tmp, fsyncs it (as the .xmf is) and renames it into place.
void finish_index(Handle& file, const std::string& final_path) {
  const std::string tmp = final_path + ".tmp";
  check_status(file.close(), "cannot close", tmp);
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int err = errno;
    if (fd >= 0) {
      ::close(fd);
    }
    ::unlink(tmp.c_str());
    throw IoError("cannot fsync '" + tmp +
                  "': " + std::error_code(err, std::generic_category()).message());
  }
  ::close(fd);
  commit_file(final_path);
}

std::string frame_group(std::size_t k) { return "/frame_" + std::to_string(k); }

// Reads a 1-D dataset's first `n` values.
template <class T>
std::vector<T> read_column(hid_t file, const char* name, hid_t mem_type, hsize_t n,
                           const std::string& path) {
  std::vector<T> out(n);
  if (n == 0) {
    return out;
  }
  const std::string what = std::string("cannot read ") + name + " in";
  Handle ds(check_id(H5Dopen2(file, name, H5P_DEFAULT), what, path), H5Dclose);
  Handle fspace(check_id(H5Dget_space(ds.get()), what, path), H5Sclose);
  const hsize_t start = 0;
  check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr),
               what, path);
  Handle mspace(check_id(H5Screate_simple(1, &n, nullptr), what, path), H5Sclose);
  check_status(H5Dread(ds.get(), mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, out.data()),
               what, path);
  return out;
}

// Members of a group, in name order.
std::vector<std::string> members(hid_t file, const char* group, const std::string& path) {
  std::vector<std::string> names;
  Handle g(check_id(H5Gopen2(file, group, H5P_DEFAULT),
                    std::string("cannot open group ") + group + " in", path),
           H5Gclose);
  const auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  check_status(H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names),
               std::string("cannot list group ") + group + " in", path);
  return names;
}

// Shape and element kind of a dataset, as an XdmfArray whose components are the size of
// dimension `vector_dim` when the rank is `vector_dim` + 1.
XdmfArray describe(hid_t file, const std::string& name, const std::string& full, int vector_dim,
                   const std::string& path) {
  const std::string what = "cannot inspect dataset " + full + " in";
  Handle ds(check_id(H5Dopen2(file, full.c_str(), H5P_DEFAULT), what, path), H5Dclose);
  Handle space(check_id(H5Dget_space(ds.get()), what, path), H5Sclose);
  Handle type(check_id(H5Dget_type(ds.get()), what, path), H5Tclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  check_status(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), what, path);
  XdmfArray a;
  a.name = name;
  a.components = rank == vector_dim + 1 ? static_cast<int>(dims.back()) : 1;
  a.unsigned_integer = H5Tget_class(type.get()) == H5T_INTEGER;
  a.precision = static_cast<int>(H5Tget_size(type.get()));
  if ((rank != vector_dim && rank != vector_dim + 1) || (a.components != 1 && a.components != 3)) {
    throw IoError("cannot describe '" + path + "' for readers: " + full + " has rank " +
                  std::to_string(rank) + ", expected " + std::to_string(vector_dim) +
                  " (scalar) or " + std::to_string(vector_dim + 1) + " with 3 components");
  }
  return a;
}

hsize_t complete_frames(hid_t file, const std::vector<const char*>& sets, const std::string& path) {
  hsize_t n = ~hsize_t{0};
  for (const char* s : sets) {
    n = std::min(n, AppendableDataset::extent_of(file, s, path));
  }
  return n;
}

}  // namespace

std::string index_name(const std::string& stem) { return stem + ".xdmf.h5"; }

std::string particle_xmf(const ParticleLayout& layout) {
  const std::string index = index_name(layout.stem);
  const XdmfArray vertices{"vertices", 1, true, 8};
  const auto position = std::find_if(layout.arrays.begin(), layout.arrays.end(),
                                     [](const XdmfArray& a) { return a.name == "position"; });
  std::string out;
  out.reserve(512 + layout.times.size() * (900 + 300 * layout.arrays.size()));
  out += kHeader;
  out += "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < layout.times.size(); ++k) {
    const std::string n = std::to_string(layout.count[k]);
    const std::string group = frame_group(k);
    append(out, "      <Grid Name=\"frame_", std::to_string(k), "\" GridType=\"Uniform\">\n",
           "        <Time Value=\"", format_double(layout.times[k]), "\"/>\n",
           "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"", n,
           "\" NodesPerElement=\"1\">\n");
    append_item(out, "          ", n, vertices, index, group + "/vertices");
    out += "        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n";
    if (position != layout.arrays.end()) {
      append_item(out, "          ", n + " 3", *position, index, group + "/position");
    }
    out += "        </Geometry>\n";
    // position again as point data: meshio's TimeSeriesReader takes the points of the
    // first frame only, so this is how its users get each frame's positions.
    for (const XdmfArray& a : layout.arrays) {
      append_attribute(out, a, "Node", n, index, group + "/" + a.name);
    }
    out += "      </Grid>\n";
  }
  out += kFooter;
  return out;
}

std::string grid_xmf(const GridLayout& layout) {
  const std::string index = index_name(layout.stem);
  const std::size_t nx = layout.cells[0], ny = layout.cells[1], nz = layout.cells[2];
  const std::size_t cells = nx * ny * nz;
  const std::size_t points = (nx + 1) * (ny + 1) * (nz + 1);
  const std::string ncell = std::to_string(cells);
  const XdmfArray hexahedra{"hexahedra", 8, true, 8};
  const XdmfArray coordinates{"points", 3, false, 8};
  const XdmfArray blocked{"blocked", 1, true, 1};
  std::string mesh =
      "        <Topology TopologyType=\"Hexahedron\" NumberOfElements=\"" + ncell + "\">\n";
  append_item(mesh, "          ", ncell + " 8", hexahedra, index, "/mesh/hexahedra");
  mesh += "        </Topology>\n        <Geometry GeometryType=\"XYZ\">\n";
  append_item(mesh, "          ", std::to_string(points) + " 3", coordinates, index,
              "/mesh/points");
  mesh += "        </Geometry>\n";
  if (layout.has_blocked) {
    append_attribute(mesh, blocked, "Cell", ncell, index, "/mesh/blocked");
  }
  std::string out;
  out.reserve(512 + layout.times.size() * (mesh.size() + 200 + 300 * layout.fields.size()));
  out += kHeader;
  out += "    <Grid Name=\"gas\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < layout.times.size(); ++k) {
    append(out, "      <Grid Name=\"frame_", std::to_string(k), "\" GridType=\"Uniform\">\n",
           "        <Time Value=\"", format_double(layout.times[k]), "\"/>\n", mesh);
    for (const XdmfArray& f : layout.fields) {
      append_attribute(out, f, "Cell", ncell, index, frame_group(k) + "/" + f.name);
    }
    out += "      </Grid>\n";
  }
  out += kFooter;
  return out;
}

void write_particle_index(const std::string& dir, const ParticleLayout& layout) {
  const std::string final_path = join_path(dir, index_name(layout.stem));
  const std::string path = final_path + ".tmp";
  const std::string source = layout.stem + ".h5";
  Handle file = create_index_file(path);
  const hid_t f = file.get();
  // Polyvertex connectivity: the first n entries of 0, 1, 2, ... for a frame of n.
  const std::uint64_t most =
      layout.count.empty() ? 0 : *std::max_element(layout.count.begin(), layout.count.end());
  std::vector<std::uint64_t> ramp(most);
  std::iota(ramp.begin(), ramp.end(), std::uint64_t{0});
  add_plain(f, "/vertex_index", H5T_STD_U64LE, H5T_NATIVE_UINT64, {most}, ramp.data(), path);
  for (std::size_t k = 0; k < layout.times.size(); ++k) {
    const std::string group = frame_group(k);
    const hsize_t n = layout.count[k];
    add_virtual(f, group + "/vertices", H5T_STD_U64LE, {n}, ".", "/vertex_index", {most}, {0}, {n},
                path);
    for (const XdmfArray& a : layout.arrays) {
      const bool vector = a.components == 3;
      std::vector<hsize_t> vdims{n}, sdims{layout.rows}, start{layout.offset[k]}, count{n};
      if (vector) {
        vdims.push_back(3);
        sdims.push_back(3);
        start.push_back(0);
        count.push_back(3);
      }
      add_virtual(f, group + "/" + a.name, file_type_of(a), vdims, source, "/particles/" + a.name,
                  sdims, start, count, path);
    }
  }
  finish_index(file, final_path);
}

void write_grid_index(const std::string& dir, const GridLayout& layout) {
  const std::string final_path = join_path(dir, index_name(layout.stem));
  const std::string path = final_path + ".tmp";
  const std::string source = layout.stem + ".h5";
  Handle file = create_index_file(path);
  const hid_t f = file.get();
  const hsize_t nx = layout.cells[0], ny = layout.cells[1], nz = layout.cells[2];
  const hsize_t cells = nx * ny * nz;
  // Cell corners, x fastest; cell (i, j, k) has index i + nx (j + ny k), as the fields.
  std::vector<double> points;
  points.reserve(3 * (nx + 1) * (ny + 1) * (nz + 1));
  for (std::size_t k = 0; k <= nz; ++k) {
    for (std::size_t j = 0; j <= ny; ++j) {
      for (std::size_t i = 0; i <= nx; ++i) {
        points.push_back(layout.lower[0] + static_cast<double>(i) * layout.spacing[0]);
        points.push_back(layout.lower[1] + static_cast<double>(j) * layout.spacing[1]);
        points.push_back(layout.lower[2] + static_cast<double>(k) * layout.spacing[2]);
      }
    }
  }
  const auto point = [&](std::size_t i, std::size_t j, std::size_t k) -> std::uint64_t {
    return i + (nx + 1) * (j + (ny + 1) * k);
  };
  // Corner order of the XDMF (and VTK) hexahedron: the lower face counter-clockwise seen
  // from above, then the upper face in the same order.
  std::vector<std::uint64_t> hexahedra;
  hexahedra.reserve(8 * cells);
  for (std::size_t k = 0; k < nz; ++k) {
    for (std::size_t j = 0; j < ny; ++j) {
      for (std::size_t i = 0; i < nx; ++i) {
        for (const std::size_t dk : {0, 1}) {
          hexahedra.insert(hexahedra.end(), {point(i, j, k + dk), point(i + 1, j, k + dk),
                                             point(i + 1, j + 1, k + dk), point(i, j + 1, k + dk)});
        }
      }
    }
  }
  add_plain(f, "/mesh/points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {points.size() / 3, 3},
            points.data(), path);
  add_plain(f, "/mesh/hexahedra", H5T_STD_U64LE, H5T_NATIVE_UINT64, {cells, 8}, hexahedra.data(),
            path);
  const std::vector<hsize_t> grid{nz, ny, nx};
  if (layout.has_blocked) {
    add_virtual(f, "/mesh/blocked", H5T_STD_U8LE, {cells}, source, "/blocked", grid, {0, 0, 0},
                grid, path);
  }
  const hsize_t frames = layout.times.size();
  for (std::size_t k = 0; k < layout.times.size(); ++k) {
    for (const XdmfArray& a : layout.fields) {
      std::vector<hsize_t> vdims{cells}, sdims{frames, nz, ny, nx}, start{k, 0, 0, 0},
          count{1, nz, ny, nx};
      if (a.components == 3) {
        vdims.push_back(3);
        sdims.push_back(3);
        start.push_back(0);
        count.push_back(3);
      }
      add_virtual(f, frame_group(k) + "/" + a.name, file_type_of(a), vdims, source,
                  "/fields/" + a.name, sdims, start, count, path);
    }
  }
  finish_index(file, final_path);
}

ParticleLayout read_particle_layout(hid_t file, const std::string& stem, const std::string& path) {
  ParticleLayout layout;
  layout.stem = stem;
  const hsize_t n = complete_frames(
      file, {"/frames/time", "/frames/step", "/frames/offset", "/frames/count"}, path);
  layout.times = read_column<double>(file, "/frames/time", H5T_NATIVE_DOUBLE, n, path);
  layout.offset = read_column<std::uint64_t>(file, "/frames/offset", H5T_NATIVE_UINT64, n, path);
  layout.count = read_column<std::uint64_t>(file, "/frames/count", H5T_NATIVE_UINT64, n, path);
  layout.rows = AppendableDataset::extent_of(file, "/particles/id", path);
  // The writer's order first (id, position, velocity, diameter), then extras by name.
  std::vector<std::string> names = members(file, "/particles", path);
  std::vector<std::string> ordered;
  for (const char* known : {"id", "position", "velocity", "diameter"}) {
    const auto it = std::find(names.begin(), names.end(), known);
    if (it != names.end()) {
      ordered.push_back(*it);
      names.erase(it);
    }
  }
  ordered.insert(ordered.end(), names.begin(), names.end());
  for (const std::string& name : ordered) {
    layout.arrays.push_back(describe(file, name, "/particles/" + name, 1, path));
  }
  return layout;
}

GridLayout read_grid_layout(hid_t file, const std::string& stem, const std::string& path) {
  GridLayout layout;
  layout.stem = stem;
  const auto read_attribute = [&](const char* name, hid_t mem_type, void* out) {
    const std::string what = std::string("cannot read attribute ") + name + " of";
    Handle attr(check_id(H5Aopen(file, name, H5P_DEFAULT), what, path), H5Aclose);
    check_status(H5Aread(attr.get(), mem_type, out), what, path);
  };
  std::array<std::uint64_t, 3> cells{};
  read_attribute("cells", H5T_NATIVE_UINT64, cells.data());
  read_attribute("lower", H5T_NATIVE_DOUBLE, layout.lower.data());
  read_attribute("spacing", H5T_NATIVE_DOUBLE, layout.spacing.data());
  for (std::size_t a = 0; a < 3; ++a) {
    layout.cells[a] = static_cast<std::size_t>(cells[a]);
  }
  const hsize_t n = complete_frames(file, {"/frames/time", "/frames/step"}, path);
  layout.times = read_column<double>(file, "/frames/time", H5T_NATIVE_DOUBLE, n, path);
  for (const std::string& name : members(file, "/fields", path)) {
    layout.fields.push_back(describe(file, name, "/fields/" + name, 4, path));
  }
  layout.has_blocked = H5Lexists(file, "/blocked", H5P_DEFAULT) > 0;
  return layout;
}

int stored_precision(hid_t file, const char* name, const std::string& path) {
  const std::string what = std::string("cannot inspect dataset ") + name + " in";
  Handle ds(check_id(H5Dopen2(file, name, H5P_DEFAULT), what, path), H5Dclose);
  Handle type(check_id(H5Dget_type(ds.get()), what, path), H5Tclose);
  return static_cast<int>(H5Tget_size(type.get()));
}

void validate_options(const OutputOptions& options, const char* who) {
  if (options.compression < 0 || options.compression > 9) {
    throw std::invalid_argument(std::string(who) + ": compression level " +
                                std::to_string(options.compression) +
                                " must be 0 (none) to 9 (gzip levels 1-9)");
  }
}

void remove_index(const std::string& dir, const std::string& stem) {
  const std::string path = join_path(dir, index_name(stem));
  ::unlink(path.c_str());
  discard_file(path);
}

}  // namespace wurster::io::detail
