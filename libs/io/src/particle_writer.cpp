#include "wurster/io/particle_writer.hpp"

#include <array>
#include <cstddef>
#include <set>
#include <string_view>
#include <utility>

#include "h5_util.hpp"
#include "xdmf.hpp"

namespace wurster::io {
namespace {

using detail::AppendableDataset;
using detail::check_status;

// 64Ki rows per chunk: 512 KiB for a scalar and 1.5 MiB for a vector column. Large enough
// that a 1e5-particle frame touches two or three chunks per dataset and the chunk index
// stays small over thousands of frames; small enough that reading one frame back (e.g.
// ParaView showing one time step) reads little beyond that frame.
constexpr hsize_t kRowsPerChunk = 65536;
// With compression a chunk that a frame fills only in part is compressed and written again
// at a new place when the next frame completes it (its compressed size changes), and in
// SWMR mode HDF5 does not reuse the space it leaves. With 65536 rows and the quickstart's
// 2830 particles per frame that rewrote each chunk 23 times and made particles.h5 3.6
// times larger than without compression; 4096 rows bound the waste to about a chunk per
// frame and column.
constexpr hsize_t kCompressedRowsPerChunk = 4096;
// Cache room for this many chunks per column, so a frame's partially written first and
// last chunks stay in memory until the next frame completes them.
constexpr std::size_t kCachedChunks = 4;
// /frames grows one entry per frame; 1024 entries (8 KiB) per chunk.
constexpr hsize_t kFramesPerChunk = 1024;
constexpr std::size_t kFrameCacheBytes = std::size_t{64} * 1024;

constexpr std::array<std::string_view, 4> kReservedNames{"id", "position", "velocity", "diameter"};

void validate_names(const std::string& stem, const std::vector<ExtraField>& extras) {
  if (!detail::is_valid_name(stem)) {
    throw std::invalid_argument("ParticleWriter: stem '" + stem +
                                "' must be non-empty, use only letters, digits and \"_-.+\" "
                                "and not start with '.'");
  }
  std::set<std::string> seen(kReservedNames.begin(), kReservedNames.end());
  for (std::size_t i = 0; i < extras.size(); ++i) {
    const std::string& name = extras[i].name;
    const std::string label = "ParticleWriter: extras[" + std::to_string(i) + "].name '" + name;
    if (!detail::is_valid_name(name)) {
      throw std::invalid_argument(label +
                                  "' must be non-empty, use only letters, digits and \"_-.+\" "
                                  "and not start with '.'");
    }
    if (!seen.insert(name).second) {
      throw std::invalid_argument(label +
                                  "' repeats a name already used under /particles (id, "
                                  "position, velocity, diameter or an earlier extra)");
    }
  }
}

void check_size(std::size_t got, std::size_t expected, const std::string& member,
                const std::string& expectation) {
  if (got != expected) {
    throw std::invalid_argument("ParticleWriter::write: ParticleFrame::" + member + " has " +
                                std::to_string(got) + " values, expected " + expectation + " = " +
                                std::to_string(expected));
  }
}

}  // namespace

struct ParticleWriter::Impl {
  std::string dir;
  std::string h5_path;
  std::string xmf_path;
  std::vector<ExtraField> extras;
  detail::Handle file;
  AppendableDataset time;
  AppendableDataset step;
  AppendableDataset offset;
  AppendableDataset count;
  AppendableDataset id;
  AppendableDataset position;
  AppendableDataset velocity;  // unused without velocity
  bool with_velocity = true;
  AppendableDataset diameter;
  std::vector<AppendableDataset> extra_columns;
  // The frames written (time, offset, count) and the arrays, as the .xmf shows them.
  detail::ParticleLayout layout;
  bool closed = false;
  bool failed = false;

  void set_paths(const std::string& d, const std::string& stem) {
    dir = d;
    h5_path = detail::join_path(dir, stem + ".h5");
    xmf_path = detail::join_path(dir, stem + ".xmf");
    layout.stem = stem;
  }
  // The arrays the .xmf shows, in the file's order; the index of an earlier run is removed.
  void set_arrays() {
    layout.arrays = {{"id", 1, true, 8}, {"position", 3, false, 8}};
    if (with_velocity) {
      layout.arrays.push_back({"velocity", 3, false, 8});
    }
    layout.arrays.push_back({"diameter", 1, false, 8});
    for (const ExtraField& e : extras) {
      layout.arrays.push_back({e.name, 1, false, 8});
    }
    // An index of an earlier run here would not match the frames about to be written.
    detail::remove_index(dir, layout.stem);
  }
  // Bytes per value of the float arrays (every array but id), for the .xmf.
  void set_float_precision(int bytes) {
    for (detail::XdmfArray& a : layout.arrays) {
      if (!a.unsigned_integer) {
        a.precision = bytes;
      }
    }
  }
  void flush() { check_status(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "cannot flush", h5_path); }
  // After reopening for a restart: the cut reaches the file, SWMR writing starts, the
  // .xmf lists the kept frames.
  void start_resumed() {
    flush();
    check_status(H5Fstart_swmr_write(file.get()), "cannot start SWMR writing of", h5_path);
    detail::write_file_atomically(xmf_path, xmf_text());
  }
  [[nodiscard]] std::string xmf_text() const { return detail::particle_xmf(layout); }
};

ParticleWriter::ParticleWriter(const std::string& dir, const std::string& stem,
                               std::vector<ExtraField> extras, OutputOptions options)
    : impl_(std::make_unique<Impl>()) {
  validate_names(stem, extras);
  detail::validate_options(options, "ParticleWriter");
  Impl& m = *impl_;
  m.extras = std::move(extras);
  m.set_paths(dir, stem);
  m.with_velocity = options.particle_velocity;
  m.set_arrays();
  m.set_float_precision(options.single_precision ? 4 : 8);

  const detail::QuietErrors quiet;
  m.file = detail::create_file(m.h5_path);
  const hid_t f = m.file.get();
  const std::string& p = m.h5_path;
  check_status(detail::create_group(f, "frames", p).close(), "cannot create group frames in", p);
  check_status(detail::create_group(f, "particles", p).close(), "cannot create group particles in",
               p);

  const hid_t f64 = H5T_IEEE_F64LE;
  const hid_t ff = options.single_precision ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;  // float arrays
  const int z = options.compression;
  const hid_t u64 = H5T_STD_U64LE;
  const hid_t mf64 = H5T_NATIVE_DOUBLE;
  const hid_t mu64 = H5T_NATIVE_UINT64;
  const std::vector<hsize_t> frame_chunk{kFramesPerChunk};
  const hsize_t rows_per_chunk = z > 0 ? kCompressedRowsPerChunk : kRowsPerChunk;
  const std::vector<hsize_t> scalar_chunk{rows_per_chunk};
  const std::vector<hsize_t> vector_chunk{rows_per_chunk, 3};
  const std::size_t scalar_cache = kCachedChunks * kRowsPerChunk * sizeof(double);
  const std::size_t vector_cache = 3 * scalar_cache;

  m.time = AppendableDataset(f, "/frames/time", f64, mf64, {}, frame_chunk, kFrameCacheBytes, "s",
                             "simulation time of each frame", p);
  m.step = AppendableDataset(f, "/frames/step", u64, mu64, {}, frame_chunk, kFrameCacheBytes, "",
                             "coupling step of each frame", p);
  m.offset = AppendableDataset(f, "/frames/offset", u64, mu64, {}, frame_chunk, kFrameCacheBytes,
                               "", "first row of each frame in /particles/*", p);
  m.count = AppendableDataset(f, "/frames/count", u64, mu64, {}, frame_chunk, kFrameCacheBytes, "",
                              "rows (particles) of each frame in /particles/*", p);
  m.id = AppendableDataset(f, "/particles/id", u64, mu64, {}, scalar_chunk, scalar_cache, "",
                           "particle id, stable across frames", p, z);
  m.position = AppendableDataset(f, "/particles/position", ff, mf64, {3}, vector_chunk,
                                 vector_cache, "m", "particle centre x y z", p, z);
  if (m.with_velocity) {
    m.velocity = AppendableDataset(f, "/particles/velocity", ff, mf64, {3}, vector_chunk,
                                   vector_cache, "m/s", "particle velocity x y z", p, z);
  }
  m.diameter = AppendableDataset(f, "/particles/diameter", ff, mf64, {}, scalar_chunk, scalar_cache,
                                 "m", "particle diameter", p, z);
  for (const ExtraField& e : m.extras) {
    m.extra_columns.emplace_back(f, "/particles/" + e.name, ff, mf64, std::vector<hsize_t>{},
                                 scalar_chunk, scalar_cache, e.unit, e.doc, p, z);
  }
  // Every object exists now; SWMR mode forbids creating more. See the crash-safety note in
  // the header for why the file runs in SWMR mode.
  check_status(H5Fstart_swmr_write(f), "cannot start SWMR writing of", p);
  detail::write_file_atomically(m.xmf_path, m.xmf_text());
}

ParticleWriter::ParticleWriter(const std::string& dir, const std::string& stem,
                               std::vector<ExtraField> extras, Resume resume)
    : impl_(std::make_unique<Impl>()) {
  validate_names(stem, extras);
  Impl& m = *impl_;
  m.extras = std::move(extras);
  m.set_paths(dir, stem);
  const detail::QuietErrors quiet;
  m.file = detail::open_file_for_resume(m.h5_path);
  const hid_t f = m.file.get();
  const std::string& p = m.h5_path;
  m.with_velocity = H5Lexists(f, "/particles/velocity", H5P_DEFAULT) > 0;
  m.set_arrays();
  m.set_float_precision(detail::stored_precision(f, "/particles/position", p));
  const hsize_t k = resume.keep_frames;
  const std::size_t scalar_cache = kCachedChunks * kRowsPerChunk * sizeof(double);
  const std::size_t vector_cache = 3 * scalar_cache;
  m.time = AppendableDataset::open_existing(f, "/frames/time", H5T_NATIVE_DOUBLE, {},
                                            kFrameCacheBytes, k, p);
  m.step = AppendableDataset::open_existing(f, "/frames/step", H5T_NATIVE_UINT64, {},
                                            kFrameCacheBytes, k, p);
  m.offset = AppendableDataset::open_existing(f, "/frames/offset", H5T_NATIVE_UINT64, {},
                                              kFrameCacheBytes, k, p);
  m.count = AppendableDataset::open_existing(f, "/frames/count", H5T_NATIVE_UINT64, {},
                                             kFrameCacheBytes, k, p);
  std::vector<double> times(k);
  std::vector<std::uint64_t> offsets(k), counts(k);
  m.time.read(0, k, times.data(), p);
  m.offset.read(0, k, offsets.data(), p);
  m.count.read(0, k, counts.data(), p);
  const hsize_t rows = k == 0 ? 0 : offsets[k - 1] + counts[k - 1];
  m.layout.times = std::move(times);
  m.layout.offset = std::move(offsets);
  m.layout.count = std::move(counts);
  m.id = AppendableDataset::open_existing(f, "/particles/id", H5T_NATIVE_UINT64, {}, scalar_cache,
                                          rows, p);
  m.position = AppendableDataset::open_existing(f, "/particles/position", H5T_NATIVE_DOUBLE, {3},
                                                vector_cache, rows, p);
  if (m.with_velocity) {
    m.velocity = AppendableDataset::open_existing(f, "/particles/velocity", H5T_NATIVE_DOUBLE, {3},
                                                  vector_cache, rows, p);
  }
  m.diameter = AppendableDataset::open_existing(f, "/particles/diameter", H5T_NATIVE_DOUBLE, {},
                                                scalar_cache, rows, p);
  for (const ExtraField& e : m.extras) {
    m.extra_columns.push_back(AppendableDataset::open_existing(
        f, "/particles/" + e.name, H5T_NATIVE_DOUBLE, {}, scalar_cache, rows, p));
  }
  m.start_resumed();
}

ParticleWriter::~ParticleWriter() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; call close() to see the error.
  }
}

void ParticleWriter::write(const ParticleFrame& frame) {
  Impl& m = *impl_;
  if (m.closed) {
    throw std::logic_error("ParticleWriter::write after close of '" + m.h5_path + "'");
  }
  if (m.failed) {
    throw IoError("ParticleWriter::write: an earlier write to '" + m.h5_path +
                  "' failed; the writer accepts no more frames");
  }
  const std::size_t n = frame.id.size();
  check_size(frame.position.size(), 3 * n, "position", "3 * id.size()");
  if (m.with_velocity) {
    check_size(frame.velocity.size(), 3 * n, "velocity", "3 * id.size()");
  }
  check_size(frame.diameter.size(), n, "diameter", "id.size()");
  check_size(frame.extras.size(), m.extras.size(), "extras", "the number of declared extras");
  for (std::size_t i = 0; i < m.extras.size(); ++i) {
    check_size(frame.extras[i].size(), n,
               "extras[" + std::to_string(i) + "] ('" + m.extras[i].name + "')", "id.size()");
  }

  const detail::QuietErrors quiet;
  bool listed = false, counted = false;  // the frame is in layout / in /frames on disk
  try {
    const std::string& p = m.h5_path;
    const std::uint64_t first_row = m.id.rows();
    m.id.append(frame.id.data(), n, p);
    m.position.append(frame.position.data(), n, p);
    if (m.with_velocity) {
      m.velocity.append(frame.velocity.data(), n, p);
    }
    m.diameter.append(frame.diameter.data(), n, p);
    for (std::size_t i = 0; i < m.extras.size(); ++i) {
      m.extra_columns[i].append(frame.extras[i].data(), n, p);
    }
    // Rows reach the file before /frames refers to them (see header). The .xmf listing
    // the new frame is staged (written, fsynced) before /frames counts it and renamed into
    // place right after: a kill between the /frames flush and the rename (the only moment
    // the two files disagree) hits a window of one system call, not of an fsync.
    m.flush();
    const std::uint64_t count = n;
    m.layout.times.push_back(frame.time);
    m.layout.offset.push_back(first_row);
    m.layout.count.push_back(count);
    listed = true;
    detail::stage_file(m.xmf_path, m.xmf_text());
    m.time.append(&frame.time, 1, p);
    m.step.append(&frame.step, 1, p);
    m.offset.append(&first_row, 1, p);
    m.count.append(&count, 1, p);
    m.flush();
    counted = true;
    detail::commit_file(m.xmf_path);
  } catch (...) {
    // The datasets may now disagree with each other; appending more would hide that.
    detail::discard_file(m.xmf_path);
    if (listed && !counted) {  // frames() counts what /frames holds
      m.layout.times.pop_back();
      m.layout.offset.pop_back();
      m.layout.count.pop_back();
    }
    m.failed = true;
    throw;
  }
}

void ParticleWriter::close() {
  Impl& m = *impl_;
  if (m.closed) {
    return;
  }
  m.closed = true;
  const detail::QuietErrors quiet;
  const std::string& p = m.h5_path;
  for (AppendableDataset* d :
       {&m.time, &m.step, &m.offset, &m.count, &m.id, &m.position, &m.diameter}) {
    d->close(p);
  }
  if (m.with_velocity) {
    m.velocity.close(p);
  }
  for (AppendableDataset& d : m.extra_columns) {
    d.close(p);
  }
  // Closing writes the final metadata and clears the SWMR "open for write" marks.
  check_status(m.file.close(), "cannot close", p);
  // Only now can the readers' index be made (see xdmf.hpp); not after a failed write,
  // whose datasets may disagree.
  if (!m.failed) {
    m.layout.rows = m.id.rows();
    detail::write_particle_index(m.dir, m.layout);
  }
}

std::uint64_t ParticleWriter::frames() const { return impl_->layout.times.size(); }

const std::string& ParticleWriter::h5_path() const { return impl_->h5_path; }

const std::string& ParticleWriter::xmf_path() const { return impl_->xmf_path; }

}  // namespace wurster::io
