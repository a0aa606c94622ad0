#include "wurster/io/recovery.hpp"

#include <filesystem>

#include "h5_util.hpp"
#include "wurster/io/io_error.hpp"
#include "xdmf.hpp"

namespace wurster::io {

void clear_write_flags(const std::string& h5_path) {
  const detail::QuietErrors quiet;
  detail::Handle fapl(
      detail::check_id(H5Pcreate(H5P_FILE_ACCESS), "cannot create file access list for", h5_path),
      H5Pclose);
  // HDF5 1.10 has no public call for this. "clear_status_flags" is the file-access
  // property that h5clear -s sets; it exists in every 1.10 and 1.12 release. Check for it
  // so a future HDF5 without it fails with a clear message rather than silently.
  const char* property = "clear_status_flags";
  if (H5Pexist(fapl.get(), property) <= 0) {
    throw IoError("cannot clear write flags of '" + h5_path +
                  "': this HDF5 has no \"clear_status_flags\" property; use h5clear -s");
  }
  hbool_t clear = true;
  detail::check_status(H5Pset(fapl.get(), property, &clear),
                       "cannot request clearing write flags of", h5_path);
  detail::Handle file(detail::check_id(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, fapl.get()),
                                       "cannot open for clearing write flags", h5_path),
                      H5Fclose);
  detail::check_status(file.close(), "cannot close after clearing write flags", h5_path);
}

void rebuild_reader_index(const std::string& h5_path) {
  const detail::QuietErrors quiet;
  const std::filesystem::path p(h5_path);
  if (p.extension() != ".h5") {
    throw IoError("cannot index '" + h5_path + "': the run file's name must end in .h5");
  }
  const std::string dir = p.parent_path().string();
  const std::string stem = p.stem().string();
  detail::Handle file(detail::check_id(H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                                       "cannot open for indexing", h5_path),
                      H5Fclose);
  const hid_t f = file.get();
  if (H5Lexists(f, "/particles", H5P_DEFAULT) > 0) {
    const detail::ParticleLayout layout = detail::read_particle_layout(f, stem, h5_path);
    detail::check_status(file.close(), "cannot close", h5_path);
    detail::write_particle_index(dir, layout);
    detail::write_file_atomically(detail::join_path(dir, stem + ".xmf"),
                                  detail::particle_xmf(layout));
  } else if (H5Lexists(f, "/fields", H5P_DEFAULT) > 0) {
    const detail::GridLayout layout = detail::read_grid_layout(f, stem, h5_path);
    detail::check_status(file.close(), "cannot close", h5_path);
    detail::write_grid_index(dir, layout);
    detail::write_file_atomically(detail::join_path(dir, stem + ".xmf"), detail::grid_xmf(layout));
  } else {
    throw IoError("cannot index '" + h5_path +
                  "': it has neither /particles (ParticleWriter) nor /fields (GridWriter)");
  }
}

}  // namespace wurster::io
