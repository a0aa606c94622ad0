// Fuzz target: a bed file (HDF5) through dem-node's readers, as dem.insertion.bed_file is
// read at start-up (dem_node.cpp): is_state_file, then read_state_file for a DEM state file
// or read_last_frame for a particles.h5. A bad input must end in dem::BedFileError.
//
// Two kinds of input:
//  - an HDF5 file (starts with HDF5's signature): read as it is. HDF5 is Debian's library,
//    not instrumented, so mutations of its structure find crashes inside HDF5 (plain
//    signals) and what our code does with what HDF5 hands it;
//  - anything else: a recipe, read with FuzzedDataProvider, for a file that HDF5 writes
//    here: the datasets and attributes of a state file or a particles.h5 (bed_file.hpp),
//    each mostly as our writers make it but with fuzzed shapes, types, counts, offsets and
//    values. This reaches the checks of our reader, which the first kind rarely gets past.
// After each input no HDF5 object may be left open (a handle our code forgot to close: a
// leak LeakSanitizer cannot see, HDF5 keeps it reachable).

#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "input_file.hpp"
#include "wurster/dem/bed_file.hpp"

namespace wd = wurster::dem;

namespace {

constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

// The element type of a dataset or attribute: usually `usual`, sometimes another one.
hid_t pick_type(FuzzedDataProvider& in, hid_t usual, bool& is_string) {
  is_string = false;
  if (in.ConsumeIntegralInRange(0, 7) != 0) return usual;
  switch (in.ConsumeIntegralInRange(0, 4)) {
    case 0:
      return H5T_NATIVE_DOUBLE;
    case 1:
      return H5T_NATIVE_UINT64;
    case 2:
      return H5T_NATIVE_INT;
    case 3:
      return H5T_NATIVE_FLOAT;
    default:
      is_string = true;
      return H5T_C_S1;
  }
}

// A fixed-length string type of a fuzzed size (the caller closes it).
hid_t string_type(FuzzedDataProvider& in) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, in.ConsumeIntegralInRange<std::size_t>(1, 40));
  return t;
}

// Bytes for `n` elements of `type`: from the input, zero-padded.
std::vector<std::uint8_t> payload(FuzzedDataProvider& in, hid_t type, std::size_t n) {
  std::vector<std::uint8_t> bytes(H5Tget_size(type) * n, 0);
  const auto given = in.ConsumeBytes<std::uint8_t>(bytes.size());
  if (!given.empty()) std::memcpy(bytes.data(), given.data(), given.size());
  return bytes;
}

// Dataset `name` of [rows] (width 1) or [rows x width] elements of `usual` type, with a
// fuzzed shape, type and values. Sometimes a huge declared extent, chunked and unwritten:
// what a file can claim without holding the data.
void dataset(FuzzedDataProvider& in, hid_t loc, const char* name, hid_t usual, hsize_t width,
             hsize_t rows) {
  if (in.ConsumeIntegralInRange(0, 15) == 0) return;  // missing
  bool is_string = false;
  hid_t type = pick_type(in, usual, is_string);
  if (is_string) type = string_type(in);
  int rank = width == 1 ? 1 : 2;
  std::array<hsize_t, 3> dims{rows, width, 2};
  if (in.ConsumeIntegralInRange(0, 7) == 0) {
    rank = in.ConsumeIntegralInRange(0, 3);
    dims[0] = in.ConsumeIntegralInRange<hsize_t>(0, 6);
    dims[1] = in.ConsumeIntegralInRange<hsize_t>(0, 4);
  }
  const bool huge = rank > 0 && in.ConsumeIntegralInRange(0, 15) == 0;
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (huge) {
    dims[0] = hsize_t{1} << in.ConsumeIntegralInRange(20, 40);
    const std::array<hsize_t, 3> chunk{64, std::max<hsize_t>(dims[1], 1), 2};
    H5Pset_chunk(dcpl, rank, chunk.data());
  }
  const hid_t space =
      rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(loc, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  if (ds >= 0 && !huge) {
    const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    if (n > 0) {
      const auto bytes = payload(in, type, n);
      H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    }
  }
  if (ds >= 0) H5Dclose(ds);
  H5Sclose(space);
  H5Pclose(dcpl);
  if (is_string) H5Tclose(type);
}

// Attribute `name` of `n` elements of `usual` type (H5T_C_S1: a scalar string of
// `text`), with a fuzzed type, count and values.
void attribute(FuzzedDataProvider& in, hid_t loc, const char* name, hid_t usual, hsize_t n,
               const std::string& text = "", std::optional<int> usual_int = std::nullopt) {
  if (in.ConsumeIntegralInRange(0, 15) == 0) return;  // missing
  bool is_string = usual == H5T_C_S1;
  hid_t type = usual;
  const bool deviate = in.ConsumeIntegralInRange(0, 5) == 0;
  if (deviate) type = pick_type(in, usual, is_string);
  const hid_t str = is_string ? H5Tcopy(H5T_C_S1) : -1;
  if (is_string) {
    H5Tset_size(str, deviate ? in.ConsumeIntegralInRange<std::size_t>(1, 40)
                             : std::max<std::size_t>(1, text.size()));
    type = str;
  }
  hsize_t count = deviate ? in.ConsumeIntegralInRange<hsize_t>(0, 4) : n;
  const hid_t space =
      !deviate && usual == H5T_C_S1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr);
  const hid_t a = H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (a >= 0) {
    const auto points = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    std::vector<std::uint8_t> bytes;
    if (!deviate && usual == H5T_C_S1) {
      bytes.assign(text.begin(), text.end());
      bytes.resize(H5Tget_size(type), 0);
    } else if (!deviate && usual_int && in.ConsumeBool()) {
      bytes.resize(sizeof(int));
      std::memcpy(bytes.data(), &*usual_int, sizeof(int));  // the value our writer gives
    } else {
      bytes = payload(in, type, points);
    }
    if (!bytes.empty()) H5Awrite(a, type, bytes.data());
    H5Aclose(a);
  }
  H5Sclose(space);
  if (str >= 0) H5Tclose(str);
}

hid_t group(hid_t loc, const char* name) {
  return H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
}

void state_file(FuzzedDataProvider& in, hid_t file) {
  const hid_t g = group(file, "/dem_state");
  attribute(in, g, "format", H5T_C_S1, 1, "wurster-dem-state");
  attribute(in, g, "version", H5T_NATIVE_INT, 1, "", 1);
  attribute(in, g, "time", H5T_NATIVE_DOUBLE, 1);
  attribute(in, g, "step", H5T_NATIVE_UINT64, 1);
  attribute(in, g, "builds", H5T_NATIVE_UINT64, 1);
  const int walls = in.ConsumeIntegralInRange(1, 2);
  attribute(in, g, "wall_names", H5T_C_S1, 1, walls == 2 ? "floor\nwall" : "floor");
  attribute(in, g, "wall_count", H5T_NATIVE_INT, 1, "", walls);
  for (const char* name :
       {"particle_material", "wall_material", "particle_particle", "particle_wall"}) {
    attribute(in, g, name, H5T_NATIVE_DOUBLE, 3);
  }
  attribute(in, g, "models", H5T_NATIVE_INT, 4);
  const auto n = in.ConsumeIntegralInRange<hsize_t>(0, 5);
  const hid_t p = group(g, "particles");
  dataset(in, p, "id", H5T_NATIVE_UINT64, 1, n);
  for (const char* name : {"position", "velocity", "angular_velocity"}) {
    dataset(in, p, name, H5T_NATIVE_DOUBLE, 3, n);
  }
  dataset(in, p, "diameter", H5T_NATIVE_DOUBLE, 1, n);
  dataset(in, p, "density", H5T_NATIVE_DOUBLE, 1, n);
  const hsize_t nf = in.ConsumeBool() ? n : 0;
  for (const char* name : {"force", "torque", "wall_force", "position_at_build"}) {
    dataset(in, p, name, H5T_NATIVE_DOUBLE, 3, nf);
  }
  H5Gclose(p);
  const auto m = in.ConsumeIntegralInRange<hsize_t>(0, 3);
  const hid_t c = group(g, "pair_contacts");
  dataset(in, c, "id", H5T_NATIVE_UINT64, 2, m);
  dataset(in, c, "shear", H5T_NATIVE_DOUBLE, 3, m);
  dataset(in, c, "rolling", H5T_NATIVE_DOUBLE, 3, m);
  H5Gclose(c);
  const auto k = in.ConsumeIntegralInRange<hsize_t>(0, 3);
  const hid_t w = group(g, "wall_contacts");
  dataset(in, w, "id", H5T_NATIVE_UINT64, 1, k);
  dataset(in, w, "wall", H5T_NATIVE_INT, 1, k);
  dataset(in, w, "part", H5T_NATIVE_INT, 1, k);
  dataset(in, w, "shear", H5T_NATIVE_DOUBLE, 3, k);
  dataset(in, w, "rolling", H5T_NATIVE_DOUBLE, 3, k);
  H5Gclose(w);
  H5Gclose(g);
}

void particles_file(FuzzedDataProvider& in, hid_t file) {
  const hid_t f = group(file, "/frames");
  const auto frames = in.ConsumeIntegralInRange<hsize_t>(0, 4);
  dataset(in, f, "time", H5T_NATIVE_DOUBLE, 1, frames);
  dataset(in, f, "step", H5T_NATIVE_UINT64, 1, frames);
  dataset(in, f, "offset", H5T_NATIVE_UINT64, 1, frames);
  dataset(in, f, "count", H5T_NATIVE_UINT64, 1, frames);
  H5Gclose(f);
  const hid_t p = group(file, "/particles");
  const auto rows = in.ConsumeIntegralInRange<hsize_t>(0, 8);
  dataset(in, p, "id", H5T_NATIVE_UINT64, 1, rows);
  dataset(in, p, "position", H5T_NATIVE_DOUBLE, 3, rows);
  dataset(in, p, "velocity", H5T_NATIVE_DOUBLE, 3, rows);
  dataset(in, p, "diameter", H5T_NATIVE_DOUBLE, 1, rows);
  H5Gclose(p);
}

// Writes the file the recipe describes to `path`.
void build(const std::uint8_t* data, std::size_t size, const std::string& path) {
  FuzzedDataProvider in(data, size);
  const bool state = in.ConsumeBool();
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) std::abort();
  if (state) {
    state_file(in, file);
  } else {
    particles_file(in, file);
  }
  H5Fclose(file);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wurster::fuzz::InputFile file;
  static const std::string built = [] {
    static std::string p = "/dev/shm/wurster-fuzz-bed-" + std::to_string(::getpid()) + ".h5";
    std::atexit([] { std::remove(p.c_str()); });
    return p;
  }();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::string path;
  if (size >= sizeof kSignature && std::memcmp(data, kSignature, sizeof kSignature) == 0) {
    path = file.write(data, size);
  } else {
    build(data, size, built);
    path = built;
  }
  try {
    if (wd::is_state_file(path)) {
      (void)wd::read_state_file(path);
    } else {
      (void)wd::read_last_frame(path);
    }
  } catch (const wd::BedFileError&) {
  }
  const ssize_t open_objects = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open_objects != 0) {
    std::fprintf(stderr, "%zd HDF5 objects left open after reading the bed file\n", open_objects);
    std::abort();
  }
  return 0;
}
