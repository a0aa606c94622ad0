// Fuzz target: a bed file (HDF5) through dem-node's readers, as dem.insertion.bed_file is
// read at start-up (dem_node.cpp): is_state_file, then read_state_file for a DEM state file
// or read_last_frame for a particles.h5. A bad input must end in dem::BedFileError.
//
// HDF5 itself parses the file's structure: the library is Debian's, not instrumented, so
// this finds what our reading code does with what HDF5 hands it (declared extents, offsets
// and counts), and crashes inside HDF5 as plain signals. After each input no HDF5 object
// may be left open (a handle our code forgot to close: a leak LeakSanitizer cannot see,
// HDF5 keeps it reachable).

#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "input_file.hpp"
#include "wurster/dem/bed_file.hpp"

namespace wd = wurster::dem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wurster::fuzz::InputFile file;
  const std::string& path = file.write(data, size);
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
