#pragma once
// Reading a bed (the last frame of a particles.h5 written by io::ParticleWriter, layout in
// libs/io/include/wurster/io/particle_writer.hpp) as the initial state of a run. The HDF5
// C API stays in the implementation: this header has no HDF5 dependency.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace wurster::dem {

/// A bed file that cannot be read; the message names the file and the dataset.
class BedFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One frame of particles.
struct Bed {
  double time = 0.0;                ///< simulation time of the frame, s
  std::uint64_t step = 0;           ///< its coupling step
  std::vector<std::uint64_t> id;    ///< [n]
  std::vector<double> position;     ///< [3n], m
  std::vector<double> velocity;     ///< [3n], m/s
  std::vector<double> diameter;     ///< [n], m
};

/// The last complete frame of `path` (the first min(extent of /frames/*) frames are
/// complete, particle_writer.hpp). Opened with H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, so a
/// file still being written, or left by a killed writer, is read too. Throws BedFileError.
[[nodiscard]] Bed read_last_frame(const std::string& path);

}  // namespace wurster::dem
