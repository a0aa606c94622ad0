#pragma once
// Gas fields on a uniform Cartesian grid to HDF5, with an XDMF file beside it so ParaView
// opens the run.
//
// Layout of <stem>.h5 (T frames written so far; grid of nx x ny x nz cells):
//   /frames/time            double [T]                   simulation time of each frame (s)
//   /frames/step            uint64 [T]                   coupling step of each frame
//   /fields/<name>          double [T x nz x ny x nx]    scalar field, cell-centred
//   /fields/<name>          double [T x nz x ny x nx x 3] vector field, xyz last
//   /blocked                uint8 [nz x ny x nx]        1 where the cell is solid (no gas)
// The root group carries attributes "cells" (uint64 [3], nx ny nz), "lower" (double [3],
// x y z of the lower corner, m) and "spacing" (double [3], cell size in x y z, m). Each
// dataset has attributes "unit" and "doc". OutputOptions (output_options.hpp) can make the
// fields float (32-bit) and gzipped. In memory a field is indexed
// i + nx * (j + ny * k), x fastest, which is the row-major order of [nz][ny][nx] on disk.
//
// <stem>.xmf is a temporal collection of Hexahedron grids (the cells as explicit
// hexahedra, so meshio reads them too) with "blocked" and every field as cell data. Its
// items are whole datasets of the reader index <stem>.xdmf.h5 (per frame, one HDF5
// virtual dataset per field mapping that frame of /fields/<name>; plus /mesh/points,
// /mesh/hexahedra and /mesh/blocked), which close() writes; see libs/io/src/xdmf.hpp for
// why. The .h5 paths in it are just file names, so the run folder can be moved.
//
// Flushing, atomic .xmf rewrite, SWMR mode, paged file space and what a killed writer
// leaves are as for ParticleWriter (particle_writer.hpp): per frame the /fields are
// written and flushed before /frames, and the complete frames are the first
// min(extent of /frames/*).
// Field names and stem follow the same rules as particle extras: letters, digits "_-.+",
// not starting with ".", no repeats.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "wurster/io/io_error.hpp"
#include "wurster/io/output_options.hpp"

namespace wurster::io {

/// Declares one field written on the grid.
struct GridField {
  std::string name;    ///< dataset name under /fields
  std::string unit;    ///< SI unit
  std::string doc;     ///< one-line description
  int components = 1;  ///< 1 (scalar) or 3 (vector, xyz interleaved per cell)
};

/// Appends frames of cell-centred fields to <dir>/<stem>.h5 and keeps <dir>/<stem>.xmf in
/// step with it. Not thread-safe: use one writer from one thread at a time.
class GridWriter {
 public:
  /// Creates (truncates) the files for a grid of cells[0] x cells[1] x cells[2] cells whose
  /// lower corner is `lower` (m) and cell size `spacing` (m). `blocked` holds 1 for each
  /// solid cell (index i + nx * (j + ny * k)); empty means no cell is solid. Throws
  /// std::invalid_argument for a zero cell count, non-positive or non-finite spacing, a
  /// non-finite corner, a bad name, components other than 1 and 3, a `blocked` of
  /// another size or a compression level outside 0-9; IoError naming the path on I/O
  /// failure. `options` says how the fields are stored.
  GridWriter(const std::string& dir, const std::string& stem, std::array<std::size_t, 3> cells,
             std::array<double, 3> lower, std::array<double, 3> spacing,
             std::vector<GridField> fields, std::vector<std::uint8_t> blocked = {},
             OutputOptions options = {});
  /// Restart of a run: reopen what an earlier writer wrote and keep its first
  /// `keep_frames` frames.
  struct Resume {
    std::uint64_t keep_frames = 0;
  };
  /// Reopens <dir>/<stem>.h5 for the same grid and fields (clearing a killed writer's
  /// mark), cuts it to the kept frames and continues after them; rewrites the .xmf.
  GridWriter(const std::string& dir, const std::string& stem, std::array<std::size_t, 3> cells,
             std::array<double, 3> lower, std::array<double, 3> spacing,
             std::vector<GridField> fields, Resume resume);
  ~GridWriter();
  GridWriter(const GridWriter&) = delete;
  GridWriter& operator=(const GridWriter&) = delete;

  /// Appends one frame: data[f] holds field f (declaration order) with cells() *
  /// components values. Throws std::invalid_argument naming the field if a span has the
  /// wrong size or the number of spans is wrong, IoError if writing fails (after which
  /// the writer refuses further frames), std::logic_error after close(). Flushes the .h5
  /// and rewrites the .xmf.
  void write(double time, std::uint64_t step, std::vector<std::span<const double>> data);
  /// Flushes and closes the .h5, then writes the reader index (also done by the
  /// destructor). Idempotent.
  void close();
  /// Frames written so far.
  [[nodiscard]] std::uint64_t frames() const;
  /// Number of cells, nx * ny * nz.
  [[nodiscard]] std::size_t cells() const;
  /// Path of the .h5 file.
  [[nodiscard]] const std::string& h5_path() const;
  /// Path of the .xmf file.
  [[nodiscard]] const std::string& xmf_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wurster::io
