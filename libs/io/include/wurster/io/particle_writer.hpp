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

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace wurster::io {

/// I/O failure (cannot create, write or flush a file); message names the file.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
  void write(const ParticleFrame& frame);
  /// Flushes and closes (also done by the destructor). Idempotent.
  void close();
  /// Frames written so far.
  [[nodiscard]] std::uint64_t frames() const;
  /// Path of the .h5 file.
  [[nodiscard]] const std::string& h5_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wurster::io
