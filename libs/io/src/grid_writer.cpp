#include "wurster/io/grid_writer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "h5_util.hpp"
#include "xdmf.hpp"

namespace wurster::io {
namespace {

using detail::AppendableDataset;
using detail::check_status;

// Aim for about 1 MiB per chunk: big enough for few chunk-index entries per frame, small
// enough that reading a slice of one frame reads little else.
constexpr std::size_t kTargetChunkBytes = std::size_t{1} << 20;
constexpr hsize_t kFramesPerChunk = 1024;
constexpr std::size_t kFrameCacheBytes = std::size_t{64} * 1024;

// Largest divisor of `n` that is at most `limit` (and at least 1). Chunk extents that
// divide the grid mean no chunk hangs over the edge, so every chunk of a frame is fully
// overwritten and HDF5 writes it directly instead of filling it first.
hsize_t largest_divisor_at_most(hsize_t n, hsize_t limit) {
  if (limit >= n) {
    return n;
  }
  for (hsize_t d = limit; d > 1; --d) {
    if (n % d == 0) {
      return d;
    }
  }
  return 1;
}

// Chunk of one frame of a field [1, nz, ny, nx(, 3)]: whole x rows always, then as many y
// rows and z planes as fit the target size.
std::vector<hsize_t> field_chunk(const std::array<std::size_t, 3>& cells, int components) {
  const hsize_t nx = cells[0];
  const hsize_t ny = cells[1];
  const hsize_t nz = cells[2];
  const hsize_t row_bytes = nx * static_cast<hsize_t>(components) * sizeof(double);
  const hsize_t plane_bytes = row_bytes * ny;
  hsize_t cz = 1;
  hsize_t cy = ny;
  if (plane_bytes <= kTargetChunkBytes) {
    cz = largest_divisor_at_most(nz, kTargetChunkBytes / plane_bytes);
  } else {
    cy = largest_divisor_at_most(ny, std::max<hsize_t>(1, kTargetChunkBytes / row_bytes));
  }
  std::vector<hsize_t> chunk{1, cz, cy, nx};
  if (components == 3) {
    chunk.push_back(3);
  }
  return chunk;
}

void validate(const std::string& stem, const std::array<std::size_t, 3>& cells,
              const std::array<double, 3>& lower, const std::array<double, 3>& spacing,
              const std::vector<GridField>& fields) {
  static constexpr std::array<char, 3> kAxis{'x', 'y', 'z'};
  if (!detail::is_valid_name(stem)) {
    throw std::invalid_argument("GridWriter: stem '" + stem +
                                "' must be non-empty, use only letters, digits and \"_-.+\" "
                                "and not start with '.'");
  }
  for (std::size_t a = 0; a < 3; ++a) {
    const std::string axis(1, kAxis[a]);
    if (cells[a] == 0) {
      throw std::invalid_argument("GridWriter: cells[" + axis + "] is 0");
    }
    if (!std::isfinite(lower[a])) {
      throw std::invalid_argument("GridWriter: lower[" + axis + "] is not finite");
    }
    if (!std::isfinite(spacing[a]) || spacing[a] <= 0.0) {
      throw std::invalid_argument("GridWriter: spacing[" + axis +
                                  "] = " + detail::format_double(spacing[a]) +
                                  " must be positive and finite");
    }
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const GridField& f = fields[i];
    const std::string label = "GridWriter: fields[" + std::to_string(i) + "] ('" + f.name + "')";
    if (!detail::is_valid_name(f.name)) {
      throw std::invalid_argument(label +
                                  ": name must be non-empty, use only letters, digits and "
                                  "\"_-.+\" and not start with '.'");
    }
    if (!seen.insert(f.name).second) {
      throw std::invalid_argument(label + ": name repeats");
    }
    if (f.components != 1 && f.components != 3) {
      throw std::invalid_argument(label + ": components = " + std::to_string(f.components) +
                                  ", must be 1 or 3");
    }
  }
}

}  // namespace

struct GridWriter::Impl {
  std::string dir;
  std::string h5_path;
  std::string xmf_path;
  std::size_t cell_count = 0;
  std::vector<GridField> fields;
  detail::Handle file;
  AppendableDataset time;
  AppendableDataset step;
  std::vector<AppendableDataset> columns;
  // Grid, fields and frame times as the .xmf shows them.
  detail::GridLayout layout;
  bool closed = false;
  bool failed = false;

  void set_up(const std::string& d, const std::string& stem, std::array<std::size_t, 3> cells,
              std::array<double, 3> lower, std::array<double, 3> spacing,
              std::vector<GridField> grid_fields) {
    dir = d;
    h5_path = detail::join_path(dir, stem + ".h5");
    xmf_path = detail::join_path(dir, stem + ".xmf");
    cell_count = cells[0] * cells[1] * cells[2];
    fields = std::move(grid_fields);
    layout.stem = stem;
    layout.cells = cells;
    layout.lower = lower;
    layout.spacing = spacing;
    for (const GridField& f : fields) {
      layout.fields.push_back({f.name, f.components, false, 8});
    }
    // An index of an earlier run here would not match the frames about to be written.
    detail::remove_index(dir, stem);
  }
  // Bytes per value of the fields, for the .xmf.
  void set_precision(int bytes) {
    for (detail::XdmfArray& a : layout.fields) {
      a.precision = bytes;
    }
  }
  void flush() { check_status(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "cannot flush", h5_path); }
  [[nodiscard]] std::string xmf_text() const { return detail::grid_xmf(layout); }
};

GridWriter::GridWriter(const std::string& dir, const std::string& stem,
                       std::array<std::size_t, 3> cells, std::array<double, 3> lower,
                       std::array<double, 3> spacing, std::vector<GridField> fields,
                       std::vector<std::uint8_t> blocked, OutputOptions options)
    : impl_(std::make_unique<Impl>()) {
  validate(stem, cells, lower, spacing, fields);
  detail::validate_options(options, "GridWriter");
  Impl& m = *impl_;
  m.set_up(dir, stem, cells, lower, spacing, std::move(fields));
  m.set_precision(options.single_precision ? 4 : 8);
  if (blocked.empty()) {
    blocked.assign(m.cell_count, 0);
  } else if (blocked.size() != m.cell_count) {
    throw std::invalid_argument("GridWriter: blocked has " + std::to_string(blocked.size()) +
                                " values, expected one per cell = " + std::to_string(m.cell_count) +
                                " (or none)");
  }
  m.layout.has_blocked = true;

  const detail::QuietErrors quiet;
  m.file = detail::create_file(m.h5_path);
  const hid_t f = m.file.get();
  const std::string& p = m.h5_path;
  // The grid description rides on the root group so the .h5 is self-contained.
  const std::array<std::uint64_t, 3> cells64{cells[0], cells[1], cells[2]};
  detail::write_array_attribute(f, "cells", H5T_STD_U64LE, H5T_NATIVE_UINT64, cells64.data(), 3, p);
  detail::write_array_attribute(f, "lower", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, lower.data(), 3, p);
  detail::write_array_attribute(f, "spacing", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, spacing.data(), 3,
                                p);
  check_status(detail::create_group(f, "frames", p).close(), "cannot create group frames in", p);
  check_status(detail::create_group(f, "fields", p).close(), "cannot create group fields in", p);
  {
    // Static, so written whole now, before SWMR mode forbids new datasets.
    const std::array<hsize_t, 3> dims{cells[2], cells[1], cells[0]};
    const std::string what = "cannot write dataset /blocked in";
    detail::Handle space(detail::check_id(H5Screate_simple(3, dims.data(), nullptr), what, p),
                         H5Sclose);
    detail::Handle ds(detail::check_id(H5Dcreate2(f, "/blocked", H5T_STD_U8LE, space.get(),
                                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                       what, p),
                      H5Dclose);
    check_status(
        H5Dwrite(ds.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, blocked.data()), what,
        p);
    detail::write_string_attribute(ds.get(), "unit", "", p);
    detail::write_string_attribute(ds.get(), "doc",
                                   "1 where the cell is solid (no gas flows: outside the vessel "
                                   "or inside a wall), 0 where gas flows",
                                   p);
    check_status(ds.close(), what, p);
  }

  const std::vector<hsize_t> frame_chunk{kFramesPerChunk};
  m.time = AppendableDataset(f, "/frames/time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, frame_chunk,
                             kFrameCacheBytes, "s", "simulation time of each frame", p);
  m.step = AppendableDataset(f, "/frames/step", H5T_STD_U64LE, H5T_NATIVE_UINT64, {}, frame_chunk,
                             kFrameCacheBytes, "", "coupling step of each frame", p);
  for (const GridField& field : m.fields) {
    std::vector<hsize_t> tail{cells[2], cells[1], cells[0]};
    if (field.components == 3) {
      tail.push_back(3);
    }
    const std::vector<hsize_t> chunk = field_chunk(cells, field.components);
    std::size_t chunk_bytes = sizeof(double);
    for (const hsize_t c : chunk) {
      chunk_bytes *= c;
    }
    // Frames are written whole, so one chunk of cache is enough; HDF5 bypasses the cache
    // for fully written chunks anyway.
    m.columns.emplace_back(
        f, "/fields/" + field.name, options.single_precision ? H5T_IEEE_F32LE : H5T_IEEE_F64LE,
        H5T_NATIVE_DOUBLE, std::move(tail), chunk, std::max(chunk_bytes, kTargetChunkBytes),
        field.unit, field.doc, p, options.compression);
  }
  // Every object exists now; SWMR mode forbids creating more (see particle_writer.hpp).
  check_status(H5Fstart_swmr_write(f), "cannot start SWMR writing of", p);
  detail::write_file_atomically(m.xmf_path, m.xmf_text());
}

GridWriter::GridWriter(const std::string& dir, const std::string& stem,
                       std::array<std::size_t, 3> cells, std::array<double, 3> lower,
                       std::array<double, 3> spacing, std::vector<GridField> fields, Resume resume)
    : impl_(std::make_unique<Impl>()) {
  validate(stem, cells, lower, spacing, fields);
  Impl& m = *impl_;
  m.set_up(dir, stem, cells, lower, spacing, std::move(fields));
  const detail::QuietErrors quiet;
  m.file = detail::open_file_for_resume(m.h5_path);
  const hid_t f = m.file.get();
  const std::string& p = m.h5_path;
  const hsize_t k = resume.keep_frames;
  m.time = AppendableDataset::open_existing(f, "/frames/time", H5T_NATIVE_DOUBLE, {},
                                            kFrameCacheBytes, k, p);
  m.step = AppendableDataset::open_existing(f, "/frames/step", H5T_NATIVE_UINT64, {},
                                            kFrameCacheBytes, k, p);
  m.layout.times.resize(k);
  m.time.read(0, k, m.layout.times.data(), p);
  m.layout.has_blocked = H5Lexists(f, "/blocked", H5P_DEFAULT) > 0;
  if (!m.fields.empty()) {
    m.set_precision(detail::stored_precision(f, ("/fields/" + m.fields[0].name).c_str(), p));
  }
  for (const GridField& field : m.fields) {
    std::vector<hsize_t> tail{cells[2], cells[1], cells[0]};
    if (field.components == 3) {
      tail.push_back(3);
    }
    const std::vector<hsize_t> chunk = field_chunk(cells, field.components);
    std::size_t chunk_bytes = sizeof(double);
    for (const hsize_t c : chunk) {
      chunk_bytes *= c;
    }
    m.columns.push_back(AppendableDataset::open_existing(
        f, "/fields/" + field.name, H5T_NATIVE_DOUBLE, std::move(tail),
        std::max(chunk_bytes, kTargetChunkBytes), k, p));
  }
  m.flush();
  check_status(H5Fstart_swmr_write(f), "cannot start SWMR writing of", p);
  detail::write_file_atomically(m.xmf_path, m.xmf_text());
}

GridWriter::~GridWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; call close() to see the error.
  }
}

void GridWriter::write(double time, std::uint64_t step, std::vector<std::span<const double>> data) {
  Impl& m = *impl_;
  if (m.closed) {
    throw std::logic_error("GridWriter::write after close of '" + m.h5_path + "'");
  }
  if (m.failed) {
    throw IoError("GridWriter::write: an earlier write to '" + m.h5_path +
                  "' failed; the writer accepts no more frames");
  }
  if (data.size() != m.fields.size()) {
    throw std::invalid_argument(
        "GridWriter::write: data has " + std::to_string(data.size()) +
        " spans, expected one per field = " + std::to_string(m.fields.size()));
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    const GridField& f = m.fields[i];
    const std::size_t expected = m.cell_count * static_cast<std::size_t>(f.components);
    if (data[i].size() != expected) {
      throw std::invalid_argument(
          "GridWriter::write: data[" + std::to_string(i) + "] ('" + f.name + "') has " +
          std::to_string(data[i].size()) + " values, expected " + std::to_string(f.components) +
          " * " + std::to_string(m.cell_count) + " cells = " + std::to_string(expected));
    }
  }

  const detail::QuietErrors quiet;
  bool listed = false, counted = false;  // the frame is in times / in /frames on disk
  try {
    const std::string& p = m.h5_path;
    for (std::size_t i = 0; i < data.size(); ++i) {
      m.columns[i].append(data[i].data(), 1, p);
    }
    // Field data reach the file before /frames counts the frame (see header); the .xmf
    // listing it is staged before and renamed into place right after /frames is flushed,
    // as in ParticleWriter::write.
    m.flush();
    m.layout.times.push_back(time);
    listed = true;
    detail::stage_file(m.xmf_path, m.xmf_text());
    m.time.append(&time, 1, p);
    m.step.append(&step, 1, p);
    m.flush();
    counted = true;
    detail::commit_file(m.xmf_path);
  } catch (...) {
    // The datasets may now disagree with each other; appending more would hide that.
    detail::discard_file(m.xmf_path);
    if (listed && !counted) {
      m.layout.times.pop_back();  // frames() counts what /frames holds
    }
    m.failed = true;
    throw;
  }
}

void GridWriter::close() {
  Impl& m = *impl_;
  if (m.closed) {
    return;
  }
  m.closed = true;
  const detail::QuietErrors quiet;
  const std::string& p = m.h5_path;
  m.time.close(p);
  m.step.close(p);
  for (AppendableDataset& d : m.columns) {
    d.close(p);
  }
  // Closing writes the final metadata and clears the SWMR "open for write" marks.
  check_status(m.file.close(), "cannot close", p);
  // Only now can the readers' index be made (see xdmf.hpp); not after a failed write.
  if (!m.failed) {
    detail::write_grid_index(m.dir, m.layout);
  }
}

std::uint64_t GridWriter::frames() const { return impl_->layout.times.size(); }

std::size_t GridWriter::cells() const { return impl_->cell_count; }

const std::string& GridWriter::h5_path() const { return impl_->h5_path; }

const std::string& GridWriter::xmf_path() const { return impl_->xmf_path; }

}  // namespace wurster::io
