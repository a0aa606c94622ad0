#pragma once
// Making a file left by a killed writer readable by programs that do not use SWMR.
//
// The writers open their .h5 in SWMR-write mode (see particle_writer.hpp). HDF5 marks
// such a file "open for write" in its superblock until it is closed. A writer that is
// killed never clears the mark, so afterwards only readers that open with
// H5F_ACC_SWMR_READ (h5py: File(path, "r", swmr=True)) can open it; plain readers such
// as ParaView's XDMF reader get "file is already open for write". The data themselves
// are intact. clear_write_flags() removes the mark, like `h5clear -s` (hdf5-tools).

#include <string>

namespace wurster::io {

/// Clears the "open for write" marks of an .h5 whose writer died, so any HDF5 reader can
/// open it. Only call it when no process is writing the file. Throws IoError naming the
/// path if the file cannot be opened or closed.
void clear_write_flags(const std::string& h5_path);

}  // namespace wurster::io
