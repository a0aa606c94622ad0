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
//   /particles/velocity     double [R x 3]        m/s
//   /particles/diameter     double [R]            m
//   /particles/<extra>      double [R]            optional per-particle scalars (e.g.
//                                                 "temperature", "liquid_mass"), declared
//                                                 at open
// Each dataset has attributes "unit" and "doc". After every frame the file is flushed and
// <stem>.xmf is rewritten atomically (temp file + rename), so at any moment both files
// describe exactly the frames that are complete, and a run stopped at any point leaves
// them readable. The XDMF is a temporal collection of Polyvertex grids referencing
// hyperslabs of the .h5 datasets.
//
// Crash safety. HDF5 1.10 promises a consistent file after a crash only in SWMR mode, so
// the file is created with the 1.10 format (H5Pset_libver_bounds latest) and switched to
// SWMR writing (H5Fstart_swmr_write) once every dataset exists. Consequences:
//   * readers need HDF5 >= 1.10;
//   * while the writer runs, and after it is killed, the file opens only with
//     H5F_ACC_RDONLY | H5F_ACC_SWMR_READ (h5py: File(path, "r", swmr=True)); plain
//     readers (ParaView) can open it once close() ran, or after clear_write_flags()
//     (recovery.hpp) on a killed writer's file;
//   * each frame is written as: /particles rows, flush, /frames entries, flush, .xmf.
//     So rows of a frame are on disk before /frames points at them. A writer killed in
//     the middle of a frame can leave extra /particles rows and, if killed between the
//     /frames datasets, /frames datasets of unequal length: the complete frames are the
//     first min(extent of /frames/*) ones, and the .xmf lists no more than that.
// Flushes go to the operating system, not to the disk (no fsync of the .h5): a killed
// process loses nothing flushed, a power cut may.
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

namespace wurster::io {

/// One frame of particle data; spans must have the sizes documented on each member.
struct ParticleFrame {
  double time = 0.0;                  ///< simulation time, s
  std::uint64_t step = 0;             ///< coupling step index
  std::span<const std::uint64_t> id;  ///< [n]
  std::span<const double> position;   ///< [3n], xyz interleaved, m
  std::span<const double> velocity;   ///< [3n], m/s
  std::span<const double> diameter;   ///< [n], m
  std::vector<std::span<const double>> extras;  ///< one [n] span per declared extra, in order
};

/// Declares an extra per-particle scalar column.
struct ExtraField {
  std::string name;  ///< dataset name under /particles
  std::string unit;  ///< SI unit
  std::string doc;   ///< one-line description
};

/// Appends frames to <dir>/<stem>.h5 and keeps <dir>/<stem>.xmf in step with it.
class ParticleWriter {
 public:
  /// Creates (truncates) the files. Throws IoError naming the path on failure.
  ParticleWriter(const std::string& dir, const std::string& stem,
                 std::vector<ExtraField> extras = {});
  ~ParticleWriter();
  ParticleWriter(const ParticleWriter&) = delete;
  ParticleWriter& operator=(const ParticleWriter&) = delete;

  /// Appends one frame; throws std::invalid_argument naming the member if a span has the
  /// wrong size, IoError if writing fails. Flushes the .h5 and rewrites the .xmf.
  /// After an IoError the writer refuses further frames (IoError); after close() write
  /// throws std::logic_error.
  void write(const ParticleFrame& frame);
  /// Flushes and closes (also done by the destructor). Idempotent.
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
