#pragma once
// The exception every writer in wurster::io throws when the file system or HDF5 fails.

#include <stdexcept>

namespace wurster::io {

/// I/O failure (cannot create, write or flush a file); message names the file.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wurster::io
