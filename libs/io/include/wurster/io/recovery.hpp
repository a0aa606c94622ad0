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

namespace wurster::io {

/// Writes the reader index <stem>.xdmf.h5 beside the run file `h5_path` (<stem>.h5, as
/// ParticleWriter or GridWriter wrote it) and rewrites <stem>.xmf to list exactly its
/// complete frames: what close() does, for a file whose writer was killed. Call it after
/// clear_write_flags() and only when no process writes the file. Throws IoError naming
/// the path if the file cannot be read or is neither a particle nor a gas-field file.
void rebuild_reader_index(const std::string& h5_path);

}  // namespace wurster::io
