#pragma once
// The XDMF side of the writers: the .xmf text and the reader index <stem>.xdmf.h5 it
// points into. Internal; both writers and the recovery after a killed writer use it.
//
// Why an index file. The run files keep all frames in a few growing datasets (particles
// stacked, fields [T x ...]), which SWMR can append to but which no reader can split into
// frames without XDMF HyperSlab items. ParaView's default (Xdmf3) readers read such items
// as empty grids and meshio does not read them at all; both read plain "file.h5:/dataset"
// items. The index holds, per frame, one HDF5 virtual dataset (VDS, HDF5 >= 1.10) per
// array that maps that frame's rows of the run file: every reader sees a whole dataset
// per frame, and no value is stored twice (a VDS holds only its mapping). New datasets
// cannot be created in a file in SWMR mode, hence a second file; it is built after the
// run file is closed (close(), or rebuild_reader_index() on a killed writer's file), as
// <index>.tmp renamed into place, so it is either complete or absent.
//
// The .xmf is the same text while the run writes and afterwards: it names the index's
// datasets, which exist once the index is built (while the writer runs, the run file is
// open for SWMR writing and plain readers cannot open it anyway).

#include <hdf5.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "wurster/io/output_options.hpp"

namespace wurster::io::detail {

/// One array the .xmf shows per frame.
struct XdmfArray {
  std::string name;               ///< dataset name in the run file's group and in the index
  int components = 1;             ///< 1 (Scalar) or 3 (Vector)
  bool unsigned_integer = false;  ///< UInt (ids, flags) rather than Float
  int precision = 8;              ///< bytes per value in the file
};

/// Index file name for a run file stem: "<stem>.xdmf.h5".
std::string index_name(const std::string& stem);

/// What describes a particle run for readers.
struct ParticleLayout {
  std::string stem;                   ///< run file is <stem>.h5
  std::vector<XdmfArray> arrays;      ///< under /particles; "position" is the geometry
  std::vector<double> times;          ///< per frame
  std::vector<std::uint64_t> offset;  ///< first row per frame
  std::vector<std::uint64_t> count;   ///< rows per frame
  std::uint64_t rows = 0;             ///< extent of /particles/* in the run file
};

/// What describes a gas-field run for readers.
struct GridLayout {
  std::string stem;
  std::array<std::size_t, 3> cells{};  ///< nx ny nz
  std::array<double, 3> lower{};
  std::array<double, 3> spacing{};
  std::vector<XdmfArray> fields;  ///< under /fields
  std::vector<double> times;
  bool has_blocked = false;  ///< the run file has /blocked (uint8 [nz ny nx])
};

/// The .xmf text of a particle run: a temporal collection of Polyvertex grids, one per
/// frame, whose items are whole datasets of the index.
std::string particle_xmf(const ParticleLayout& layout);
/// The .xmf text of a gas run: per frame a Hexahedron grid (points and cells of the
/// index's /mesh) with the fields and "blocked" as cell data.
std::string grid_xmf(const GridLayout& layout);

/// Writes <dir>/<stem>.xdmf.h5 for the (closed) run file <dir>/<stem>.h5. Throws IoError.
void write_particle_index(const std::string& dir, const ParticleLayout& layout);
void write_grid_index(const std::string& dir, const GridLayout& layout);

/// Reads the layouts back from a run file opened read-only (for the recovery of a killed
/// writer's output). The frames are the first min(extent of /frames/*). Throws IoError.
ParticleLayout read_particle_layout(hid_t file, const std::string& stem, const std::string& path);
GridLayout read_grid_layout(hid_t file, const std::string& stem, const std::string& path);

/// Bytes per value (4 or 8) of dataset `name` in `file`, for a writer continuing a file.
int stored_precision(hid_t file, const char* name, const std::string& path);

/// Throws std::invalid_argument ("<who>: ...") for options the writers cannot apply.
void validate_options(const OutputOptions& options, const char* who);

/// Removes a stale index (a new or resumed writer: its frames are about to change).
void remove_index(const std::string& dir, const std::string& stem);

}  // namespace wurster::io::detail
