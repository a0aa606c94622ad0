#pragma once
// Particle trajectories to HDF5, with an XDMF file beside it so ParaView opens the run.
//
// Layout of <stem>.h5 (N particles, T frames written so far; N may change per frame):
//   /frames/time            double [T]            simulation time of each frame (s)
//   /frames/step            uint64 [T]            coupling step of each frame
//   /frames/offset          uint64 [T]            first row of each frame in /particles/*
//   /frames/count           uint64 [T]            rows of each frame
//   /particles/id           uint64 [R]            all frames' rows stacked (R = sum count)
//   /particles/position     double [R x 3]        m
//   /particles/velocity     double [R x 3]        m/s (absent with
//                                                 OutputOptions::particle_velocity false)
//   /particles/diameter     double [R]            m
//   /particles/<extra>      double [R]            optional per-particle scalars (e.g.
//                                                 "temperature", "liquid_mass"), declared
//                                                 at open
// Each dataset has attributes "unit" and "doc". With OutputOptions::single_precision the
// double columns of /particles are float (32-bit) instead; with compression every
// /particles dataset is shuffled and gzipped (output_options.hpp). After every frame the file is
// flushed and <stem>.xmf is rewritten atomically (temp file + rename), so both files describe
// exactly the frames that are complete (but for the one rename after the flush that completes a
// frame), and a run stopped at any point leaves them readable. The XDMF is a temporal
// collection of Polyvertex grids, one per frame, with id, position, velocity, diameter
// and the extras as point data. Its items are whole datasets of the reader index
// <stem>.xdmf.h5: per frame, one HDF5 virtual dataset per array that maps the frame's rows
// of /particles/<name> (no data stored twice), written by close() once the .h5 is closed,
// or by rebuild_reader_index() (recovery.hpp) for a killed writer's file. Readers that
// cannot split a dataset into frames (ParaView's default Xdmf3 readers, meshio) read
// these; libs/io/src/xdmf.hpp gives the details.
//
// Crash safety (the writing process killed, SIGKILL included). HDF5 1.10 promises
// nothing for a file whose writer dies; two measures keep every flushed frame readable:
//   * SWMR. The file uses the 1.10 format (H5Pset_libver_bounds latest) and switches to
//     SWMR writing (H5Fstart_swmr_write) once every dataset exists, so HDF5 orders its
//     metadata writes such that the file on disk is consistent at every moment.
//   * Paged file space, 4 KiB pages (H5Pset_file_space_strategy PAGE). SWMR assumes each
//     write() lands whole, but a SIGKILL can stop a write() between two pages of the
//     page cache. Without paging, some chunk-index blocks straddle page boundaries; one
//     kill in about 700 tore one (checksum failure: frames flushed long before became
//     unreadable). With paging every metadata block under 4 KiB lies inside one page
//     (strace: no metadata write crosses a 4 KiB boundary; 1300 kills, none torn). Larger blocks
//     appear only when a dataset passes about 8000 chunks (5e8 particle rows); those are
//     not covered by this argument.
// Not covered: power loss or an operating-system crash. The .h5 is flushed to the OS,
// never fsynced (the .xmf is).
// Consequences for readers:
//   * they need HDF5 >= 1.10;
//   * while the writer runs, and after it is killed, the file opens only with
//     H5F_ACC_RDONLY | H5F_ACC_SWMR_READ (h5py: File(path, "r", swmr=True)). Plain
//     readers (ParaView) can open it once close() ran, or after clear_write_flags()
//     (recovery.hpp) on a killed writer's file. A SWMR reader retries a block that fails
//     its checksum with doubling sleeps, 100 times by default: on a damaged file it
//     hangs for hours (set H5Pset_metadata_read_attempts to a few); a plain reader fails
//     at once;
//   * each frame is written as: /particles rows, flush, the .xmf listing it staged
//     (<stem>.xmf.tmp written and fsynced), /frames entries, flush, the staged .xmf renamed
//     over <stem>.xmf. So rows of a frame are on disk before /frames or the .xmf point at
//     them, and the two disagree only during that rename (a writer killed after the flush
//     and before the rename leaves the previous .xmf, one frame short of /frames). A writer killed
//     in the middle of a frame can leave extra /particles rows and, if killed between the /frames
//     datasets, /frames datasets of unequal length: the complete frames are the first min(extent of
//     /frames/*) ones, and the .xmf lists no more than that.
//
// Names. stem and extra names may use letters, digits and "_-.+", must not start with
// "." and extras must not repeat or be one of id/position/velocity/diameter; otherwise
// the constructor throws std::invalid_argument.

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wurster/io/io_error.hpp"
#include "wurster/io/output_options.hpp"

namespace wurster::io {

/// One frame of particle data; spans must have the sizes documented on each member.
struct ParticleFrame {
  double time = 0.0;                            ///< simulation time, s
  std::uint64_t step = 0;                       ///< coupling step index
  std::span<const std::uint64_t> id;            ///< [n]
  std::span<const double> position;             ///< [3n], xyz interleaved, m
  std::span<const double> velocity;             ///< [3n], m/s (not read without velocity)
  std::span<const double> diameter;             ///< [n], m
  std::vector<std::span<const double>> extras;  ///< one [n] span per declared extra, in order
};

/// Declares an extra per-particle scalar column.
struct ExtraField {
  std::string name;  ///< dataset name under /particles
  std::string unit;  ///< SI unit
  std::string doc;   ///< one-line description
};

/// Appends frames to <dir>/<stem>.h5 and keeps <dir>/<stem>.xmf in step with it. Not
/// thread-safe: use one writer from one thread at a time.
class ParticleWriter {
 public:
  /// Creates (truncates) the files, storing float arrays as `options` says. Throws
  /// IoError naming the path on failure, std::invalid_argument for a compression level
  /// outside 0-9.
  ParticleWriter(const std::string& dir, const std::string& stem,
                 std::vector<ExtraField> extras = {}, OutputOptions options = {});
  /// Restart of a run: reopen what an earlier writer wrote and keep its first
  /// `keep_frames` frames (later ones, and rows of a frame cut short, are cut off).
  struct Resume {
    std::uint64_t keep_frames = 0;
  };
  /// Reopens <dir>/<stem>.h5 (clearing a killed writer's mark) with the same extras and
  /// continues after the kept frames, in the types and filters the file has, with velocity
  /// when the file has it; rewrites the
  /// .xmf. IoError if the file has fewer
  /// frames or lacks a dataset.
  ParticleWriter(const std::string& dir, const std::string& stem, std::vector<ExtraField> extras,
                 Resume resume);
  ~ParticleWriter();
  ParticleWriter(const ParticleWriter&) = delete;
  ParticleWriter& operator=(const ParticleWriter&) = delete;

  /// Appends one frame; throws std::invalid_argument naming the member if a span has the
  /// wrong size, IoError if writing fails. Flushes the .h5 and rewrites the .xmf.
  /// After an IoError the writer refuses further frames (IoError); after close() write
  /// throws std::logic_error.
  void write(const ParticleFrame& frame);
  /// Flushes and closes the .h5, then writes the reader index (also done by the
  /// destructor). Idempotent.
  void close();
  /// Frames written so far.
  [[nodiscard]] std::uint64_t frames() const;
  /// Path of the .h5 file.
  [[nodiscard]] const std::string& h5_path() const;
  /// Path of the .xmf file.
  [[nodiscard]] const std::string& xmf_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wurster::io
