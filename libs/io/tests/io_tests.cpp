// Tests of wurster_io: frames read back exactly with the HDF5 C API, the XDMF follows the
// frames, argument and I/O errors, and what a reader sees while the writer runs and after
// it is killed with SIGKILL.

#include <gtest/gtest.h>
#include <hdf5.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "wurster/io/grid_writer.hpp"
#include "wurster/io/particle_writer.hpp"
#include "wurster/io/recovery.hpp"
#include "wurster/io/run_dir.hpp"

namespace fs = std::filesystem;
using wurster::io::ExtraField;
using wurster::io::GridField;
using wurster::io::GridWriter;
using wurster::io::IoError;
using wurster::io::ParticleFrame;
using wurster::io::ParticleWriter;

namespace {

// ---------------------------------------------------------------------------------------
// Test data

// One particle frame owning its arrays. Values are deterministic in (frame, row) so a
// reader in another process can recompute them, and use non-round numbers and ids above
// 2^63 so any conversion on the way would show.
struct Frame {
  double time = 0.0;
  std::uint64_t step = 0;
  std::vector<std::uint64_t> id;
  std::vector<double> position;
  std::vector<double> velocity;
  std::vector<double> diameter;
  std::vector<std::vector<double>> extras;

  [[nodiscard]] ParticleFrame view() const {
    ParticleFrame f;
    f.time = time;
    f.step = step;
    f.id = id;
    f.position = position;
    f.velocity = velocity;
    f.diameter = diameter;
    for (const auto& e : extras) {
      f.extras.emplace_back(e);
    }
    return f;
  }
};

Frame make_frame(std::uint64_t k, std::size_t n, std::size_t n_extras) {
  Frame f;
  f.time = 0.1 * static_cast<double>(k) + 1e-3;
  f.step = 10 * k + 3;
  f.id.resize(n);
  f.position.resize(3 * n);
  f.velocity.resize(3 * n);
  f.diameter.resize(n);
  f.extras.assign(n_extras, std::vector<double>(n));
  const double kd = static_cast<double>(k);
  for (std::size_t i = 0; i < n; ++i) {
    const double id = static_cast<double>(i);
    f.id[i] = (std::uint64_t{1} << 63) + k * 1000003 + i;
    for (std::size_t c = 0; c < 3; ++c) {
      const double cd = static_cast<double>(c);
      f.position[3 * i + c] = 0.05 * std::sin(1.3 * kd + 0.7 * id + cd);
      f.velocity[3 * i + c] = 0.3 * std::cos(0.9 * kd + 0.11 * id - cd);
    }
    f.diameter[i] = 1e-3 * (1.0 + 0.1 * std::sin(id + kd));
    for (std::size_t e = 0; e < n_extras; ++e) {
      f.extras[e][i] = 300.0 + static_cast<double>(e) + 1e-4 * id + 0.37 * kd;
    }
  }
  return f;
}

std::vector<ExtraField> two_extras() {
  return {{"temperature", "K", "particle temperature"},
          {"liquid_mass", "kg", "coating liquid held on the surface"}};
}

// ---------------------------------------------------------------------------------------
// Files and processes

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "wurster_io_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `body` in a forked child that exits with its return value (99 if it throws). The
// child leaves through _exit so it runs no atexit handler of this test process (HDF5's
// included).
pid_t spawn(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int rc = 99;
    try {
      rc = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
    }
    ::_exit(rc);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) {
    return WEXITSTATUS(status);
  }
  if (WIFSIGNALED(status)) {
    return 128 + WTERMSIG(status);
  }
  return -1;
}

// A pipe in each direction between test and child.
struct Channel {
  std::array<int, 2> to_parent{-1, -1};
  std::array<int, 2> to_child{-1, -1};
  Channel() {
    if (::pipe(to_parent.data()) != 0 || ::pipe(to_child.data()) != 0) {
      throw std::runtime_error("pipe failed");
    }
  }
  ~Channel() {
    for (int fd : {to_parent[0], to_parent[1], to_child[0], to_child[1]}) {
      if (fd >= 0) {
        ::close(fd);
      }
    }
  }
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;
  // Each side closes the ends it does not use, so a dead peer shows up as end of file.
  void parent_side() {
    ::close(to_parent[1]);
    ::close(to_child[0]);
    to_parent[1] = to_child[0] = -1;
  }
  void child_side() {
    ::close(to_parent[0]);
    ::close(to_child[1]);
    to_parent[0] = to_child[1] = -1;
  }
};

void send(int fd, char c) {
  while (::write(fd, &c, 1) != 1) {
  }
}

// Next byte from `fd`, or -1 on end of file or after `timeout_ms` without data.
int receive(int fd, int timeout_ms = 60000) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) {
    return -1;
  }
  char c = 0;
  return ::read(fd, &c, 1) == 1 ? static_cast<unsigned char>(c) : -1;
}

// Output of a shell command, or nullopt-like empty string with ok=false on failure.
bool run_capture(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    return false;
  }
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) {
    output += buf.data();
  }
  return ::pclose(pipe) == 0;
}

// The Debian interpreter, which is the one python3-h5py is installed for (a python3 found
// first on PATH, e.g. a pyenv shim, may lack h5py and is slow to start).
std::string python() {
  return fs::exists("/usr/bin/python3") ? std::string("/usr/bin/python3") : std::string("python3");
}

bool have_python() { return std::system((python() + " -c pass >/dev/null 2>&1").c_str()) == 0; }

bool have_h5py() {
  return std::system((python() + " -c 'import h5py' >/dev/null 2>&1").c_str()) == 0;
}

// ---------------------------------------------------------------------------------------
// Reading back with the HDF5 C API

// Silences HDF5's error printing while a test provokes an expected failure.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// H5F_ACC_* expand to function calls, so this cannot be constexpr.
const unsigned kSwmrRead = H5F_ACC_RDONLY | H5F_ACC_SWMR_READ;

class H5In {
 public:
  H5In(const std::string& path, unsigned flags) {
    const QuietHdf5 quiet;
    // A SWMR reader retries a block whose checksum fails, with back-off, for as long as
    // an hour: right for a live writer that will finish the block, a hang for a dead
    // one. A few attempts make a damaged file fail the test instead of stalling it.
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if ((flags & H5F_ACC_SWMR_READ) != 0) {
      H5Pset_metadata_read_attempts(fapl, 4);
    }
    id_ = H5Fopen(path.c_str(), flags, fapl);
    H5Pclose(fapl);
  }
  ~H5In() {
    if (id_ >= 0) {
      H5Fclose(id_);
    }
  }
  H5In(const H5In&) = delete;
  H5In& operator=(const H5In&) = delete;
  [[nodiscard]] bool ok() const { return id_ >= 0; }
  [[nodiscard]] hid_t get() const { return id_; }
  /// Closes the file now (HDF5 refuses a second open with other flags while it is open).
  void close() {
    if (id_ >= 0) {
      H5Fclose(id_);
    }
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

std::vector<hsize_t> extent(hid_t file, const std::string& name) {
  const hid_t ds = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (ds < 0) {
    return {};
  }
  const hid_t space = H5Dget_space(ds);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(ds);
  return dims;
}

// Rows [first, first + rows) of dataset `name`, all other dimensions whole; rows = -1
// means to the end.
template <class T>
std::vector<T> read_rows(hid_t file, const std::string& name, hid_t mem_type, hsize_t first = 0,
                         hsize_t rows = ~hsize_t{0}) {
  const hid_t ds = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (ds < 0) {
    return {};
  }
  const hid_t space = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  if (rows == ~hsize_t{0}) {
    rows = dims[0] - first;
  }
  std::vector<hsize_t> start(dims.size(), 0);
  std::vector<hsize_t> count = dims;
  start[0] = first;
  count[0] = rows;
  std::size_t total = 1;
  for (hsize_t c : count) {
    total *= c;
  }
  std::vector<T> out(total);
  if (total > 0) {
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    const hid_t mem = H5Screate_simple(rank, count.data(), nullptr);
    if (H5Dread(ds, mem_type, mem, space, H5P_DEFAULT, out.data()) < 0) {
      out.clear();
    }
    H5Sclose(mem);
  }
  H5Sclose(space);
  H5Dclose(ds);
  return out;
}

std::vector<double> read_doubles(hid_t file, const std::string& name, hsize_t first = 0,
                                 hsize_t rows = ~hsize_t{0}) {
  return read_rows<double>(file, name, H5T_NATIVE_DOUBLE, first, rows);
}

std::vector<std::uint64_t> read_u64(hid_t file, const std::string& name, hsize_t first = 0,
                                    hsize_t rows = ~hsize_t{0}) {
  return read_rows<std::uint64_t>(file, name, H5T_NATIVE_UINT64, first, rows);
}

std::string read_string_attribute(hid_t file, const std::string& object, const char* name) {
  const hid_t attr = H5Aopen_by_name(file, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) {
    return "<missing>";
  }
  const hid_t type = H5Aget_type(attr);
  std::string buf(H5Tget_size(type), '\0');
  H5Aread(attr, type, buf.data());
  H5Tclose(type);
  H5Aclose(attr);
  return std::string(buf.c_str());
}

template <class T>
std::vector<T> read_array_attribute(hid_t file, const char* name, hid_t mem_type) {
  const hid_t attr = H5Aopen_by_name(file, "/", name, H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) {
    return {};
  }
  const hid_t space = H5Aget_space(attr);
  std::vector<T> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Aread(attr, mem_type, out.data());
  H5Sclose(space);
  H5Aclose(attr);
  return out;
}

// Number of complete frames: the shortest /frames dataset (see particle_writer.hpp).
hsize_t complete_frames(hid_t file, const std::vector<std::string>& frame_sets) {
  hsize_t t = ~hsize_t{0};
  for (const auto& name : frame_sets) {
    const auto dims = extent(file, name);
    t = std::min(t, dims.empty() ? 0 : dims[0]);
  }
  return t;
}

const std::vector<std::string> kParticleFrameSets{"/frames/time", "/frames/step", "/frames/offset",
                                                  "/frames/count"};

// Checks frame `k` of an open particle file against `expected`, exactly.
void expect_frame(hid_t file, std::uint64_t k, const Frame& expected,
                  const std::vector<std::string>& extra_names) {
  SCOPED_TRACE("frame " + std::to_string(k));
  const std::uint64_t offset = read_u64(file, "/frames/offset", k, 1).at(0);
  const std::uint64_t count = read_u64(file, "/frames/count", k, 1).at(0);
  ASSERT_EQ(count, expected.id.size());
  EXPECT_EQ(read_doubles(file, "/frames/time", k, 1).at(0), expected.time);
  EXPECT_EQ(read_u64(file, "/frames/step", k, 1).at(0), expected.step);
  EXPECT_EQ(read_u64(file, "/particles/id", offset, count), expected.id);
  EXPECT_EQ(read_doubles(file, "/particles/position", offset, count), expected.position);
  EXPECT_EQ(read_doubles(file, "/particles/velocity", offset, count), expected.velocity);
  EXPECT_EQ(read_doubles(file, "/particles/diameter", offset, count), expected.diameter);
  for (std::size_t e = 0; e < extra_names.size(); ++e) {
    EXPECT_EQ(read_doubles(file, "/particles/" + extra_names[e], offset, count),
              expected.extras.at(e))
        << extra_names[e];
  }
}

// ---------------------------------------------------------------------------------------
// XDMF parsing (plain text: the format is ours, a regex per element is enough)

// Per grid of a particle .xmf, its NumberOfElements; ~0 for a grid whose geometry is not
// the index's dataset of its own frame (<stem>.xdmf.h5:/frame_<g>/position).
std::vector<std::uint64_t> particle_grids(const std::string& xmf, const std::string& stem = "run") {
  std::vector<std::uint64_t> out;
  const std::string marker = "<Grid Name=\"frame_";
  const std::regex elements(R"re(TopologyType="Polyvertex" NumberOfElements="(\d+)")re");
  for (std::size_t pos = xmf.find(marker); pos != std::string::npos;) {
    const std::size_t next = xmf.find(marker, pos + 1);
    const std::string grid = xmf.substr(pos, next == std::string::npos ? next : next - pos);
    const std::string geometry =
        ">" + stem + ".xdmf.h5:/frame_" + std::to_string(out.size()) + "/position<";
    std::smatch m;
    if (std::regex_search(grid, m, elements) && grid.find(geometry) != std::string::npos) {
      out.push_back(std::stoull(m[1].str()));
    } else {
      out.push_back(~std::uint64_t{0});
    }
    pos = next;
  }
  return out;
}

// Frame `k` as the reader index shows it: whole datasets /frame_<k>/*, which are virtual
// datasets mapping the run file's rows; checked exactly against `expected`.
void expect_index_frame(hid_t index, std::uint64_t k, const Frame& expected,
                        const std::vector<std::string>& extra_names) {
  SCOPED_TRACE("index frame " + std::to_string(k));
  const std::string g = "/frame_" + std::to_string(k) + "/";
  const std::size_t n = expected.id.size();
  std::vector<std::uint64_t> ramp(n);
  for (std::size_t i = 0; i < n; ++i) {
    ramp[i] = i;
  }
  EXPECT_EQ(extent(index, g + "vertices"), std::vector<hsize_t>{n});
  EXPECT_EQ(read_u64(index, g + "vertices"), ramp);
  EXPECT_EQ(extent(index, g + "position"), (std::vector<hsize_t>{n, 3}));
  EXPECT_EQ(read_u64(index, g + "id"), expected.id);
  EXPECT_EQ(read_doubles(index, g + "position"), expected.position);
  EXPECT_EQ(read_doubles(index, g + "velocity"), expected.velocity);
  EXPECT_EQ(read_doubles(index, g + "diameter"), expected.diameter);
  for (std::size_t e = 0; e < extra_names.size(); ++e) {
    EXPECT_EQ(read_doubles(index, g + extra_names[e]), expected.extras.at(e)) << extra_names[e];
  }
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) {
    ++n;
  }
  return n;
}

// Whether python3 parses the file as XML (skips silently where python3 is missing).
void expect_well_formed_xml(const std::string& path) {
  if (!have_python()) {
    return;
  }
  std::string out;
  EXPECT_TRUE(run_capture(
      python() + " -c 'import sys,xml.etree.ElementTree as E; E.parse(sys.argv[1])' '" + path + "'",
      out))
      << path << " is not well-formed XML";
}

// ---------------------------------------------------------------------------------------
// ParticleWriter

TEST(ParticleWriter, WritesFramesAndReadsBackExactly) {
  TempDir dir;
  // Sizes cross the 65536-row chunk boundary, include an empty frame and shrink and grow.
  const std::vector<std::size_t> sizes{5, 0, 70000, 3, 66000};
  std::vector<Frame> frames;
  {
    ParticleWriter writer(dir.path(), "run", two_extras());
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      frames.push_back(make_frame(k, sizes[k], 2));
      writer.write(frames.back().view());
      EXPECT_EQ(writer.frames(), k + 1);
    }
    EXPECT_EQ(writer.h5_path(), dir.file("run.h5"));
    EXPECT_EQ(writer.xmf_path(), dir.file("run.xmf"));
    writer.close();
    writer.close();  // idempotent
  }
  // A closed file opens without SWMR.
  H5In in(dir.file("run.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  const hid_t f = in.get();
  std::uint64_t rows = 0;
  for (std::size_t s : sizes) {
    rows += s;
  }
  EXPECT_EQ(extent(f, "/frames/time"), std::vector<hsize_t>{sizes.size()});
  EXPECT_EQ(extent(f, "/particles/id"), std::vector<hsize_t>{rows});
  EXPECT_EQ(extent(f, "/particles/position"), (std::vector<hsize_t>{rows, 3}));
  EXPECT_EQ(extent(f, "/particles/velocity"), (std::vector<hsize_t>{rows, 3}));
  EXPECT_EQ(extent(f, "/particles/liquid_mass"), std::vector<hsize_t>{rows});

  // The whole columns equal the frames stacked, and the frame table points at them.
  std::vector<std::uint64_t> all_id;
  std::vector<double> all_pos;
  std::vector<double> all_temp;
  std::vector<std::uint64_t> offsets;
  std::uint64_t next = 0;
  for (const Frame& fr : frames) {
    all_id.insert(all_id.end(), fr.id.begin(), fr.id.end());
    all_pos.insert(all_pos.end(), fr.position.begin(), fr.position.end());
    all_temp.insert(all_temp.end(), fr.extras[0].begin(), fr.extras[0].end());
    offsets.push_back(next);
    next += fr.id.size();
  }
  EXPECT_EQ(read_u64(f, "/particles/id"), all_id);
  EXPECT_EQ(read_doubles(f, "/particles/position"), all_pos);
  EXPECT_EQ(read_doubles(f, "/particles/temperature"), all_temp);
  EXPECT_EQ(read_u64(f, "/frames/offset"), offsets);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    expect_frame(f, k, frames[k], {"temperature", "liquid_mass"});
  }

  // Every dataset documents itself.
  const std::vector<std::pair<std::string, std::string>> units{
      {"/frames/time", "s"},           {"/frames/step", ""},
      {"/frames/offset", ""},          {"/frames/count", ""},
      {"/particles/id", ""},           {"/particles/position", "m"},
      {"/particles/velocity", "m/s"},  {"/particles/diameter", "m"},
      {"/particles/temperature", "K"}, {"/particles/liquid_mass", "kg"}};
  for (const auto& [name, unit] : units) {
    EXPECT_EQ(read_string_attribute(f, name, "unit"), unit) << name;
    const std::string doc = read_string_attribute(f, name, "doc");
    EXPECT_FALSE(doc.empty() || doc == "<missing>") << name;
  }
  EXPECT_EQ(read_string_attribute(f, "/particles/liquid_mass", "doc"),
            "coating liquid held on the surface");

  // close() wrote the reader index, whose per-frame datasets are these frames.
  EXPECT_FALSE(fs::exists(dir.file("run.xdmf.h5.tmp")));
  H5In index(dir.file("run.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    expect_index_frame(index.get(), k, frames[k], {"temperature", "liquid_mass"});
  }
  EXPECT_EQ(extent(index.get(), "/frame_5/id"), std::vector<hsize_t>{}) << "only 5 frames";
}

TEST(ParticleWriter, ANewWriterRemovesAStaleIndex) {
  TempDir dir;
  {
    ParticleWriter writer(dir.path(), "run");
    writer.write(make_frame(0, 3, 0).view());
  }
  ASSERT_TRUE(fs::exists(dir.file("run.xdmf.h5")));
  ParticleWriter again(dir.path(), "run");
  EXPECT_FALSE(fs::exists(dir.file("run.xdmf.h5")));
  again.write(make_frame(0, 4, 0).view());
  again.close();
  H5In index(dir.file("run.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  expect_index_frame(index.get(), 0, make_frame(0, 4, 0), {});
}

// Number of values `v` rounded to float, as single precision stores them.
std::vector<double> as_float(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    out[i] = static_cast<double>(static_cast<float>(v[i]));
  }
  return out;
}

// Bytes per value and filter ids of a dataset.
std::pair<std::size_t, std::vector<H5Z_filter_t>> storage_of(hid_t file, const std::string& name) {
  const hid_t ds = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (ds < 0) {
    return {0, {}};
  }
  const hid_t type = H5Dget_type(ds);
  const std::size_t size = H5Tget_size(type);
  H5Tclose(type);
  const hid_t dcpl = H5Dget_create_plist(ds);
  std::vector<H5Z_filter_t> filters;
  for (int i = 0; i < H5Pget_nfilters(dcpl); ++i) {
    unsigned flags = 0;
    std::size_t n = 0;
    filters.push_back(
        H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &n, nullptr, 0, nullptr, nullptr));
  }
  H5Pclose(dcpl);
  H5Dclose(ds);
  return {size, filters};
}

TEST(ParticleWriter, SinglePrecisionAndCompressionOptions) {
  TempDir dir;
  const std::vector<std::size_t> sizes{70000, 3};
  std::vector<Frame> frames;
  {
    ParticleWriter writer(dir.path(), "run", two_extras(), {true, 4});
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      frames.push_back(make_frame(k, sizes[k], 2));
      writer.write(frames.back().view());
    }
  }
  H5In in(dir.file("run.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  const std::vector<H5Z_filter_t> shuffle_deflate{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE};
  for (const char* name : {"/particles/position", "/particles/velocity", "/particles/diameter",
                           "/particles/temperature", "/particles/liquid_mass"}) {
    EXPECT_EQ(storage_of(in.get(), name), std::make_pair(std::size_t{4}, shuffle_deflate)) << name;
  }
  // Ids stay exact integers, times stay double; ids are compressed too.
  EXPECT_EQ(storage_of(in.get(), "/particles/id"), std::make_pair(std::size_t{8}, shuffle_deflate));
  EXPECT_EQ(storage_of(in.get(), "/frames/time").first, 8U);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::uint64_t offset = k == 0 ? 0 : sizes[0];
    EXPECT_EQ(read_u64(in.get(), "/particles/id", offset, sizes[k]), frames[k].id);
    EXPECT_EQ(read_doubles(in.get(), "/particles/position", offset, sizes[k]),
              as_float(frames[k].position));
    EXPECT_EQ(read_doubles(in.get(), "/particles/liquid_mass", offset, sizes[k]),
              as_float(frames[k].extras[1]));
  }
  // The .xmf and the index follow the stored types.
  const std::string xmf = slurp(dir.file("run.xmf"));
  // geometry, position, velocity, diameter and the two extras, per frame.
  EXPECT_EQ(count_of(xmf, "NumberType=\"Float\" Precision=\"4\""), 2U * 6U);
  EXPECT_EQ(count_of(xmf, "NumberType=\"Float\" Precision=\"8\""), 0U);
  EXPECT_EQ(count_of(xmf, "NumberType=\"UInt\" Precision=\"8\""), 2U * 2U);
  H5In index(dir.file("run.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(storage_of(index.get(), "/frame_1/velocity").first, 4U);
  EXPECT_EQ(read_doubles(index.get(), "/frame_1/velocity"), as_float(frames[1].velocity));
  EXPECT_THROW(ParticleWriter(dir.path(), "bad", {}, {false, 10}), std::invalid_argument);
  EXPECT_THROW(ParticleWriter(dir.path(), "bad", {}, {false, -1}), std::invalid_argument);
}

// OutputOptions::particle_velocity false: no velocity dataset, none in the .xmf or the
// index, the frames' velocity spans are not read (here empty); a resumed writer follows the
// file and keeps writing without velocity.
TEST(ParticleWriter, WithoutVelocityNoFileOrReaderHasOne) {
  TempDir dir;
  std::vector<Frame> frames;
  {
    ParticleWriter writer(dir.path(), "run", two_extras(), {true, 1, false});
    for (std::size_t k = 0; k < 2; ++k) {
      frames.push_back(make_frame(k, 5000, 2));
      ParticleFrame v = frames.back().view();
      v.velocity = {};
      writer.write(v);
    }
  }
  {
    // Keep the first frame, write a new second one.
    ParticleWriter writer(dir.path(), "run", two_extras(), ParticleWriter::Resume{1});
    frames[1] = make_frame(7, 4000, 2);
    ParticleFrame v = frames[1].view();
    v.velocity = {};
    writer.write(v);
    EXPECT_EQ(writer.frames(), 2U);
  }
  H5In in(dir.file("run.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  EXPECT_EQ(H5Lexists(in.get(), "/particles/velocity", H5P_DEFAULT), 0);
  EXPECT_EQ(extent(in.get(), "/particles/position"), (std::vector<hsize_t>{9000, 3}));
  EXPECT_EQ(read_doubles(in.get(), "/particles/position", 5000, 4000),
            as_float(frames[1].position));
  const std::string xmf = slurp(dir.file("run.xmf"));
  EXPECT_EQ(count_of(xmf, "Name=\"velocity\""), 0U);
  EXPECT_EQ(count_of(xmf, "Name=\"diameter\""), 2U);
  H5In index(dir.file("run.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(H5Lexists(index.get(), "/frame_1/velocity", H5P_DEFAULT), 0);
  EXPECT_EQ(read_doubles(index.get(), "/frame_1/position"), as_float(frames[1].position));
}

// The crash-safety measures of particle_writer.hpp, checked on the file itself so a
// change of create_file() cannot drop them silently.
TEST(ParticleWriter, FileUsesPagedFileSpaceOfOneOsPage) {
  TempDir dir;
  { ParticleWriter writer(dir.path(), "run"); }
  H5In in(dir.file("run.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  const hid_t fcpl = H5Fget_create_plist(in.get());
  H5F_fspace_strategy_t strategy = H5F_FSPACE_STRATEGY_FSM_AGGR;
  hbool_t persist = true;
  hsize_t threshold = 0;
  hsize_t page = 0;
  EXPECT_GE(H5Pget_file_space_strategy(fcpl, &strategy, &persist, &threshold), 0);
  EXPECT_GE(H5Pget_file_space_page_size(fcpl, &page), 0);
  H5Pclose(fcpl);
  EXPECT_EQ(strategy, H5F_FSPACE_STRATEGY_PAGE);
  EXPECT_EQ(page, 4096U);
}

TEST(ParticleWriter, H5pyReadsTheClosedFile) {
  if (!have_h5py()) {
    GTEST_SKIP() << "python3 h5py not available";
  }
  TempDir dir;
  {
    ParticleWriter writer(dir.path(), "run", two_extras());
    for (std::uint64_t k = 0; k < 3; ++k) {
      writer.write(make_frame(k, 100 + k, 2).view());
    }
  }  // destructor closes
  std::string out;
  ASSERT_TRUE(
      run_capture(python() +
                      " -c 'import sys,h5py; f=h5py.File(sys.argv[1],\"r\"); "
                      "print(list(f[\"frames/count\"][:]), f[\"particles/position\"].shape, "
                      "f[\"particles/temperature\"].attrs[\"unit\"].decode())' '" +
                      dir.file("run.h5") + "'",
                  out));
  EXPECT_EQ(out, "[100, 101, 102] (303, 3) K\n");
}

TEST(ParticleWriter, XdmfListsExactlyTheFramesWritten) {
  TempDir dir;
  ParticleWriter writer(dir.path(), "run", two_extras());
  const std::string xmf_path = dir.file("run.xmf");
  // Present, and empty, before the first frame.
  std::string xmf = slurp(xmf_path);
  EXPECT_NE(xmf.find("<Xdmf Version=\"3.0\">"), std::string::npos);
  EXPECT_NE(xmf.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_TRUE(particle_grids(xmf).empty());
  expect_well_formed_xml(xmf_path);

  const std::vector<std::size_t> sizes{4, 9, 0, 2};
  std::vector<std::uint64_t> expected;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    writer.write(make_frame(k, sizes[k], 2).view());
    expected.push_back(sizes[k]);
    xmf = slurp(xmf_path);
    SCOPED_TRACE("after frame " + std::to_string(k));
    EXPECT_EQ(particle_grids(xmf), expected);
    const std::size_t n = k + 1;
    EXPECT_EQ(count_of(xmf, "TopologyType=\"Polyvertex\""), n);
    EXPECT_EQ(count_of(xmf, "<Geometry GeometryType=\"XYZ\">"), n);
    EXPECT_EQ(count_of(xmf, "<Time Value="), n);
    // id, position (again, for meshio), velocity, diameter and both extras in every grid.
    EXPECT_EQ(count_of(xmf, "<Attribute "), 6 * n);
    EXPECT_EQ(count_of(xmf, "<Attribute Name=\"velocity\" AttributeType=\"Vector\""), n);
    EXPECT_EQ(count_of(xmf, "<Attribute Name=\"position\" AttributeType=\"Vector\""), n);
    EXPECT_EQ(count_of(xmf, "<Attribute Name=\"liquid_mass\""), n);
    // Whole datasets of the index only, by bare file name: no hyperslabs, no run file.
    EXPECT_EQ(count_of(xmf, "HyperSlab"), 0U);
    EXPECT_EQ(count_of(xmf, "run.h5"), 0U);
    // vertices, position twice, id, velocity, diameter and two extras.
    EXPECT_EQ(count_of(xmf, "Format=\"HDF\">run.xdmf.h5:/frame_"), 8 * n);
    EXPECT_EQ(count_of(xmf, "Format=\"HDF\">"), 8 * n);
    EXPECT_EQ(count_of(xmf, dir.path()), 0U) << "absolute path in the XDMF";
    EXPECT_EQ(count_of(xmf, "<DataItem Dimensions=\"" + std::to_string(sizes[k]) +
                                " 3\" NumberType=\"Float\" Precision=\"8\" "
                                "Format=\"HDF\">run.xdmf.h5:/frame_" +
                                std::to_string(k) + "/"),
              3U);  // geometry, position, velocity
    EXPECT_FALSE(fs::exists(xmf_path + ".tmp"));
    expect_well_formed_xml(xmf_path);
  }
  // Times are written exactly (shortest round-trip decimal).
  const std::regex time_re(R"re(<Time Value="([^"]+)"/>)re");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(xmf.begin(), xmf.end(), time_re);
       it != std::sregex_iterator(); ++it) {
    times.push_back(std::strtod((*it)[1].str().c_str(), nullptr));
  }
  ASSERT_EQ(times.size(), sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    EXPECT_EQ(times[k], make_frame(k, 0, 0).time);
  }
}

TEST(ParticleWriter, WrongSpanSizesThrowNamingTheMember) {
  TempDir dir;
  ParticleWriter writer(dir.path(), "run", two_extras());
  const Frame good = make_frame(0, 10, 2);

  const auto expect_invalid = [&](const ParticleFrame& f, const std::string& member) {
    try {
      writer.write(f);
      ADD_FAILURE() << "no exception for " << member;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(member), std::string::npos) << e.what();
    }
  };
  ParticleFrame f = good.view();
  f.position = f.position.first(29);
  expect_invalid(f, "position");
  f = good.view();
  f.velocity = f.velocity.first(3);
  expect_invalid(f, "velocity");
  f = good.view();
  f.diameter = f.diameter.first(9);
  expect_invalid(f, "diameter");
  f = good.view();
  f.extras.pop_back();
  expect_invalid(f, "extras");
  f = good.view();
  f.extras[1] = f.extras[1].first(0);
  expect_invalid(f, "extras[1] ('liquid_mass')");

  // Nothing was written, and the writer still works.
  EXPECT_EQ(writer.frames(), 0U);
  writer.write(good.view());
  writer.close();
  H5In in(dir.file("run.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  EXPECT_EQ(extent(in.get(), "/particles/id"), std::vector<hsize_t>{10});
  expect_frame(in.get(), 0, good, {"temperature", "liquid_mass"});
}

TEST(ParticleWriter, UnwritableDirectoryThrowsIoErrorNamingThePath) {
  TempDir dir;
  // A folder below a regular file cannot exist, whoever runs the test (root included).
  const std::string blocker = dir.file("not_a_dir");
  std::ofstream(blocker) << "x";
  for (const std::string& bad : {blocker + "/sub", dir.file("missing/deeper")}) {
    try {
      ParticleWriter writer(bad, "run");
      ADD_FAILURE() << "no exception for " << bad;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(bad + "/run.h5"), std::string::npos) << e.what();
    }
  }
}

TEST(ParticleWriter, RejectsBadNames) {
  TempDir dir;
  EXPECT_THROW(ParticleWriter(dir.path(), ""), std::invalid_argument);
  EXPECT_THROW(ParticleWriter(dir.path(), "a/b"), std::invalid_argument);
  EXPECT_THROW(ParticleWriter(dir.path(), "run", {{"position", "m", "clash"}}),
               std::invalid_argument);
  EXPECT_THROW(ParticleWriter(dir.path(), "run", {{"t", "K", ""}, {"t", "K", ""}}),
               std::invalid_argument);
  EXPECT_THROW(ParticleWriter(dir.path(), "run", {{"a:b", "", ""}}), std::invalid_argument);
}

TEST(ParticleWriter, WriteAfterCloseIsALogicError) {
  TempDir dir;
  ParticleWriter writer(dir.path(), "run");
  writer.write(make_frame(0, 3, 0).view());
  writer.close();
  EXPECT_THROW(writer.write(make_frame(1, 3, 0).view()), std::logic_error);
  EXPECT_EQ(writer.frames(), 1U);
}

// The writer runs in a child process so the reader here is a real second process, not
// a second handle onto the writer's own HDF5 state.
TEST(ParticleWriter, FileIsReadableWhileTheWriterIsOpen) {
  TempDir dir;
  const std::string h5 = dir.file("run.h5");
  Channel ch;
  const pid_t pid = spawn([&] {
    ch.child_side();
    ParticleWriter writer(dir.path(), "run", two_extras());
    writer.write(make_frame(0, 1000, 2).view());
    writer.write(make_frame(1, 70000, 2).view());
    send(ch.to_parent[1], 'A');
    if (receive(ch.to_child[0]) != 'B') {
      return 2;
    }
    writer.write(make_frame(2, 5, 2).view());
    send(ch.to_parent[1], 'C');
    if (receive(ch.to_child[0]) != 'D') {
      return 3;
    }
    writer.close();
    return 0;
  });
  ASSERT_GT(pid, 0);
  ch.parent_side();
  ASSERT_EQ(receive(ch.to_parent[0]), 'A');
  {
    // Plain read-only opening is refused while a SWMR writer has the file (documented in
    // particle_writer.hpp); SWMR read-only opening works and sees both flushed frames.
    EXPECT_FALSE(H5In(h5, H5F_ACC_RDONLY).ok());
    H5In in(h5, kSwmrRead);
    ASSERT_TRUE(in.ok());
    EXPECT_EQ(complete_frames(in.get(), kParticleFrameSets), 2U);
    expect_frame(in.get(), 0, make_frame(0, 1000, 2), {"temperature", "liquid_mass"});
    expect_frame(in.get(), 1, make_frame(1, 70000, 2), {"temperature", "liquid_mass"});
  }
  if (have_h5py()) {
    std::string out;
    EXPECT_TRUE(run_capture(python() +
                                " -c 'import sys,h5py; f=h5py.File(sys.argv[1],\"r\","
                                "swmr=True); print(list(f[\"frames/count\"][:]))' '" +
                                h5 + "'",
                            out));
    EXPECT_EQ(out, "[1000, 70000]\n");
  }
  send(ch.to_child[1], 'B');
  ASSERT_EQ(receive(ch.to_parent[0]), 'C');
  {
    H5In in(h5, kSwmrRead);
    ASSERT_TRUE(in.ok());
    EXPECT_EQ(complete_frames(in.get(), kParticleFrameSets), 3U);
    expect_frame(in.get(), 2, make_frame(2, 5, 2), {"temperature", "liquid_mass"});
  }
  send(ch.to_child[1], 'D');
  EXPECT_EQ(wait_exit(pid), 0);
  H5In closed(h5, H5F_ACC_RDONLY);
  EXPECT_TRUE(closed.ok()) << "a closed file must open without SWMR";
}

// Frame sizes of the SIGKILL test: around 20k particles, changing every frame.
std::size_t kill_test_size(std::uint64_t k) { return 20000 + 1733 * (k % 7); }

// Kills a writer at several moments after its third frame, so some kills land inside a
// write, and checks every flushed frame, the .xmf and the recovery.
void kill_writer_and_recover(const wurster::io::OutputOptions& options) {
  for (const int delay_us : {0, 300, 1000, 2500, 5000, 10000, 20000, 40000}) {
    SCOPED_TRACE("kill " + std::to_string(delay_us) + " us after frame 3");
    TempDir dir;
    const std::string h5 = dir.file("run.h5");
    Channel ch;
    const pid_t pid = spawn([&] {
      ch.child_side();
      ParticleWriter writer(dir.path(), "run", {{"temperature", "K", "particle temperature"}},
                            options);
      for (std::uint64_t k = 0; k < 10000; ++k) {
        writer.write(make_frame(k, kill_test_size(k), 1).view());
        send(ch.to_parent[1], 'F');  // frame k is flushed and listed in the .xmf
      }
      return 0;
    });
    ASSERT_GT(pid, 0);
    ch.parent_side();
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(receive(ch.to_parent[0]), 'F');
    }
    ::usleep(static_cast<useconds_t>(delay_us));
    ::kill(pid, SIGKILL);
    EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
    std::uint64_t reported = 3;
    while (receive(ch.to_parent[0], 0) == 'F') {
      ++reported;
    }

    // The killed writer never cleared the "open for write" mark: plain opening fails,
    // SWMR reading works.
    EXPECT_FALSE(H5In(h5, H5F_ACC_RDONLY).ok());
    hsize_t complete = 0;
    hsize_t stray_rows = 0;  // rows of the frame the kill interrupted
    {
      H5In in(h5, kSwmrRead);
      ASSERT_TRUE(in.ok());
      complete = complete_frames(in.get(), kParticleFrameSets);
      EXPECT_GE(complete, reported);
      std::uint64_t rows = 0;
      for (std::uint64_t k = 0; k < complete; ++k) {
        expect_frame(in.get(), k, make_frame(k, kill_test_size(k), 1), {"temperature"});
        rows += kill_test_size(k);
      }
      const auto dims = extent(in.get(), "/particles/id");
      ASSERT_EQ(dims.size(), 1U);
      EXPECT_GE(dims[0], rows);
      stray_rows = dims[0] - rows;
    }
    // The XDMF lists only complete frames, with the right counts.
    const auto grids = particle_grids(slurp(dir.file("run.xmf")));
    EXPECT_GE(grids.size(), reported);
    EXPECT_LE(grids.size(), complete);
    for (std::uint64_t g = 0; g < grids.size(); ++g) {
      EXPECT_EQ(grids[g], kill_test_size(g));
    }
    expect_well_formed_xml(dir.file("run.xmf"));
    // The killed writer never wrote the index.
    EXPECT_FALSE(fs::exists(dir.file("run.xdmf.h5")));

    // After clear_write_flags any reader opens it and sees the same frames.
    wurster::io::clear_write_flags(h5);
    H5In plain(h5, H5F_ACC_RDONLY);
    ASSERT_TRUE(plain.ok());
    EXPECT_EQ(complete_frames(plain.get(), kParticleFrameSets), complete);
    if (complete > 0) {
      expect_frame(plain.get(), complete - 1,
                   make_frame(complete - 1, kill_test_size(complete - 1), 1), {"temperature"});
    }
    // rebuild_reader_index writes the index and an .xmf of exactly the complete frames.
    wurster::io::rebuild_reader_index(h5);
    const auto rebuilt = particle_grids(slurp(dir.file("run.xmf")));
    ASSERT_EQ(rebuilt.size(), complete);
    for (std::uint64_t g = 0; g < rebuilt.size(); ++g) {
      EXPECT_EQ(rebuilt[g], kill_test_size(g));
    }
    H5In index(dir.file("run.xdmf.h5"), H5F_ACC_RDONLY);
    ASSERT_TRUE(index.ok());
    for (const std::uint64_t k : {std::uint64_t{0}, std::uint64_t{complete - 1}}) {
      expect_index_frame(index.get(), k, make_frame(k, kill_test_size(k), 1), {"temperature"});
    }
    std::printf(
        "[ info ] kill after %5d us: %llu frames reported, %llu complete in file, "
        "%llu rows of an unfinished frame\n",
        delay_us, static_cast<unsigned long long>(reported),
        static_cast<unsigned long long>(complete), static_cast<unsigned long long>(stray_rows));
  }
}

// The marker makes a run directory; its lock says whether a process of the run lives.
TEST(RunDir, MarkerLockAndRepairOfAKilledWritersFiles) {
  TempDir dir;
  EXPECT_FALSE(wurster::io::is_run_dir(dir.path()));
  EXPECT_FALSE(wurster::io::lock_run_dir(dir.path()).held());  // no marker: nothing to lock
  const std::string h5 = dir.file("particles.h5");
  Channel ch;
  // A child marks the run, writes two frames and is killed with the file open (as the
  // launcher and coupler of a SIGKILLed run).
  const pid_t pid = spawn([&] {
    ch.child_side();
    const auto lock = wurster::io::mark_run_dir(dir.path(), "test-1");
    ParticleWriter writer(dir.path(), "particles", {});
    for (std::uint64_t k = 0; k < 2; ++k) writer.write(make_frame(k, 100, 0).view());
    send(ch.to_parent[1], 'F');
    ::pause();
    return 0;
  });
  ASSERT_GT(pid, 0);
  ch.parent_side();
  ASSERT_EQ(receive(ch.to_parent[0]), 'F');
  EXPECT_TRUE(wurster::io::is_run_dir(dir.path()));
  EXPECT_NE(slurp(dir.file(".wurster-run")).find("run_id: test-1"), std::string::npos);
  EXPECT_TRUE(wurster::io::run_in_use(dir.path()));
  EXPECT_TRUE(wurster::io::has_write_flags(h5));
  EXPECT_THROW((void)wurster::io::repair_run_dir(dir.path()), IoError);  // alive: untouched
  EXPECT_TRUE(wurster::io::has_write_flags(h5));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);

  EXPECT_FALSE(wurster::io::run_in_use(dir.path()));  // the kernel dropped the dead's lock
  EXPECT_FALSE(H5In(h5, H5F_ACC_RDONLY).ok());
  EXPECT_EQ(wurster::io::repair_run_dir(dir.path()), std::vector<std::string>{h5});
  EXPECT_FALSE(wurster::io::has_write_flags(h5));
  H5In plain(h5, H5F_ACC_RDONLY);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(complete_frames(plain.get(), kParticleFrameSets), 2U);
  // A second repair finds nothing to clear and leaves the file as it is.
  const auto mtime = fs::last_write_time(h5);
  EXPECT_TRUE(wurster::io::repair_run_dir(dir.path()).empty());
  EXPECT_EQ(fs::last_write_time(h5), mtime);
  // A file that is no HDF5 file, or too short, carries no marks.
  std::ofstream(dir.file("other.h5")) << "not hdf5";
  EXPECT_FALSE(wurster::io::has_write_flags(dir.file("other.h5")));
  EXPECT_FALSE(wurster::io::has_write_flags(dir.file("absent.h5")));
}

TEST(RunDir, ALinkOrAFolderWithoutMarkerIsNoRunDirectory) {
  TempDir dir;
  fs::create_directories(dir.file("run"));
  (void)wurster::io::mark_run_dir(dir.file("run"), "x");
  EXPECT_TRUE(wurster::io::is_run_dir(dir.file("run")));
  fs::create_directory_symlink(dir.file("run"), dir.file("link"));
  EXPECT_FALSE(wurster::io::is_run_dir(dir.file("link")));
  fs::create_directories(dir.file("plain"));
  fs::create_symlink(dir.file("run/.wurster-run"), dir.file("plain/.wurster-run"));
  EXPECT_FALSE(wurster::io::is_run_dir(dir.file("plain")));
  std::ofstream(dir.file("file")) << "x";
  EXPECT_FALSE(wurster::io::is_run_dir(dir.file("file")));
}

TEST(ParticleWriter, SigkillLeavesAFileWithEveryFlushedFrame) { kill_writer_and_recover({}); }

// Compressed chunks change size when a frame completes a partly written chunk, so HDF5
// moves them in the file; SWMR orders those index updates too. These 8 kills check it;
// the 1300-kill argument of particle_writer.hpp was made for uncompressed files only.
TEST(ParticleWriter, SigkillLeavesACompressedFileWithEveryFlushedFrame) {
  kill_writer_and_recover({false, 4});
}

TEST(ParticleWriter, ClearWriteFlagsOnAMissingFileThrowsIoError) {
  TempDir dir;
  EXPECT_THROW(wurster::io::clear_write_flags(dir.file("absent.h5")), IoError);
}

TEST(ParticleWriter, RebuildReaderIndexRefusesOtherFiles) {
  TempDir dir;
  EXPECT_THROW(wurster::io::rebuild_reader_index(dir.file("absent.h5")), IoError);
  const std::string other = dir.file("other.h5");
  H5Fclose(H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  try {
    wurster::io::rebuild_reader_index(other);
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("neither /particles"), std::string::npos) << e.what();
  }
}

// Informational timing: 100,000 particles per frame, with and without two extras.
TEST(ParticleWriterTiming, HundredThousandParticlesPerFrame) {
  constexpr std::size_t kN = 100000;
  constexpr int kFrames = 10;
  for (const std::size_t extras : {std::size_t{0}, std::size_t{2}}) {
    TempDir dir;
    std::vector<ExtraField> fields = two_extras();
    fields.resize(extras);
    std::vector<Frame> frames;
    frames.reserve(2);
    for (int k = 0; k < 2; ++k) {
      frames.push_back(make_frame(static_cast<std::uint64_t>(k), kN, extras));
    }
    ParticleWriter writer(dir.path(), "run", fields);
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < kFrames; ++k) {
      writer.write(frames[static_cast<std::size_t>(k % 2)].view());
    }
    writer.close();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double bytes_per_frame = static_cast<double>(kN * (8 + 24 + 24 + 8 + 8 * extras));
    const double ms = 1e3 * seconds / kFrames;
    const double mb_s = bytes_per_frame * kFrames / seconds / 1e6;
    std::printf("[ info ] %zu particles, %zu extras: %.2f ms/frame, %.0f MB/s (%.1f MB/frame)\n",
                kN, extras, ms, mb_s, bytes_per_frame / 1e6);
    RecordProperty("ms_per_frame_extras_" + std::to_string(extras), std::to_string(ms));
    EXPECT_EQ(
        fs::file_size(dir.file("run.h5")) >= static_cast<std::uintmax_t>(bytes_per_frame * kFrames),
        true);
  }
}

// Informational timing: close() of a 300-frame run (about the 3 s quickstart), which writes the
// reader index (one virtual dataset per array and frame); the index file must open and hold every
// frame.
TEST(ParticleWriterTiming, IndexOfThreeHundredFrames) {
  TempDir dir;
  ParticleWriter writer(dir.path(), "run", two_extras());
  const Frame frame = make_frame(0, 10, 2);
  for (int k = 0; k < 300; ++k) {
    writer.write(frame.view());
  }
  const auto start = std::chrono::steady_clock::now();
  writer.close();
  const double ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto bytes = fs::file_size(dir.file("run.xdmf.h5"));
  std::printf("[ info ] close() with the index of 300 frames x 7 arrays: %.0f ms, %.2f MB\n", ms,
              static_cast<double>(bytes) / 1e6);
  H5In index(dir.file("run.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(read_doubles(index.get(), "/frame_299/liquid_mass"), frame.extras[1]);
}

// ---------------------------------------------------------------------------------------
// GridWriter

constexpr std::array<std::size_t, 3> kCells{5, 4, 3};  // nx ny nz
constexpr std::array<double, 3> kLower{-0.1, 0.2, 0.3};
constexpr std::array<double, 3> kSpacing{0.01, 0.02, 0.03};

std::vector<GridField> gas_fields() {
  return {{"pressure", "Pa", "gas pressure", 1},
          {"velocity", "m/s", "gas velocity", 3},
          {"alpha", "", "gas volume fraction", 1}};
}

// Field f of frame t; value encodes (t, f, cell, component) so misplacement shows.
std::vector<double> grid_data(std::uint64_t t, std::size_t f, int components) {
  const std::size_t cells = kCells[0] * kCells[1] * kCells[2];
  std::vector<double> v(cells * static_cast<std::size_t>(components));
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = static_cast<double>(t) * 1000.0 + static_cast<double>(f) * 100.0 +
           0.1 * static_cast<double>(i) + 1e-9;
  }
  return v;
}

std::vector<std::vector<double>> grid_frame(std::uint64_t t) {
  std::vector<std::vector<double>> out;
  const auto fields = gas_fields();
  for (std::size_t f = 0; f < fields.size(); ++f) {
    out.push_back(grid_data(t, f, fields[f].components));
  }
  return out;
}

std::vector<std::span<const double>> spans(const std::vector<std::vector<double>>& data) {
  return {data.begin(), data.end()};
}

TEST(GridWriter, WritesFramesAndReadsBackExactly) {
  TempDir dir;
  constexpr int kFrames = 3;
  {
    GridWriter writer(dir.path(), "gas", kCells, kLower, kSpacing, gas_fields());
    EXPECT_EQ(writer.cells(), 60U);
    for (int t = 0; t < kFrames; ++t) {
      const auto data = grid_frame(static_cast<std::uint64_t>(t));
      writer.write(0.25 * t, 7 * static_cast<std::uint64_t>(t), spans(data));
    }
    EXPECT_EQ(writer.frames(), 3U);
  }
  H5In in(dir.file("gas.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  const hid_t f = in.get();
  EXPECT_EQ(read_doubles(f, "/frames/time"), (std::vector<double>{0.0, 0.25, 0.5}));
  EXPECT_EQ(read_u64(f, "/frames/step"), (std::vector<std::uint64_t>{0, 7, 14}));
  EXPECT_EQ(extent(f, "/fields/pressure"), (std::vector<hsize_t>{3, 3, 4, 5}));
  EXPECT_EQ(extent(f, "/fields/velocity"), (std::vector<hsize_t>{3, 3, 4, 5, 3}));
  const auto fields = gas_fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::vector<double> all;
    for (int t = 0; t < kFrames; ++t) {
      const auto d = grid_data(static_cast<std::uint64_t>(t), i, fields[i].components);
      all.insert(all.end(), d.begin(), d.end());
    }
    EXPECT_EQ(read_doubles(f, "/fields/" + fields[i].name), all) << fields[i].name;
    EXPECT_EQ(read_string_attribute(f, "/fields/" + fields[i].name, "unit"), fields[i].unit);
    EXPECT_EQ(read_string_attribute(f, "/fields/" + fields[i].name, "doc"), fields[i].doc);
  }
  // Cell (i, j, k) = (4, 1, 2) of the velocity at frame 1: index i + nx*(j + ny*k) in
  // memory, element [1][2][1][4][c] on disk.
  const std::size_t cell = 4 + 5 * (1 + 4 * 2);
  const auto frame1 = read_doubles(f, "/fields/velocity", 1, 1);
  const auto expected = grid_data(1, 1, 3);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(frame1.at(((std::size_t{2} * 4 + 1) * 5 + 4) * 3 + c), expected.at(3 * cell + c));
  }
  EXPECT_EQ(read_string_attribute(f, "/frames/time", "unit"), "s");
  EXPECT_EQ(read_array_attribute<std::uint64_t>(f, "cells", H5T_NATIVE_UINT64),
            (std::vector<std::uint64_t>{5, 4, 3}));
  EXPECT_EQ(read_array_attribute<double>(f, "lower", H5T_NATIVE_DOUBLE),
            (std::vector<double>{-0.1, 0.2, 0.3}));
  EXPECT_EQ(read_array_attribute<double>(f, "spacing", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0.01, 0.02, 0.03}));
}

// A blocked mask for kCells: cell c solid when c % 7 == 3.
std::vector<std::uint8_t> some_blocked() {
  std::vector<std::uint8_t> b(kCells[0] * kCells[1] * kCells[2]);
  for (std::size_t c = 0; c < b.size(); ++c) {
    b[c] = c % 7 == 3 ? 1 : 0;
  }
  return b;
}

TEST(GridWriter, XdmfDescribesHexahedraWithCellDataPerFrame) {
  TempDir dir;
  GridWriter writer(dir.path(), "gas", kCells, kLower, kSpacing, gas_fields(), some_blocked());
  const std::string path = dir.file("gas.xmf");
  EXPECT_EQ(count_of(slurp(path), "<Grid Name=\"frame_"), 0U);
  expect_well_formed_xml(path);
  for (std::size_t t = 0; t < 3; ++t) {
    const auto data = grid_frame(t);
    writer.write(0.5 * static_cast<double>(t), t, spans(data));
    const std::string xmf = slurp(path);
    SCOPED_TRACE("after frame " + std::to_string(t));
    const std::size_t n = t + 1;
    EXPECT_NE(xmf.find("<Xdmf Version=\"3.0\">"), std::string::npos);
    EXPECT_EQ(count_of(xmf, "<Grid Name=\"frame_"), n);
    EXPECT_EQ(
        count_of(xmf, "<Time Value=\"" + std::to_string(t / 2) + (t % 2 == 1 ? ".5" : "") + "\"/>"),
        1U);
    // 60 cells, 6 x 5 x 4 = 120 corners.
    EXPECT_EQ(count_of(xmf, "TopologyType=\"Hexahedron\" NumberOfElements=\"60\""), n);
    EXPECT_EQ(count_of(xmf,
                       "Dimensions=\"60 8\" NumberType=\"UInt\" Precision=\"8\" "
                       "Format=\"HDF\">gas.xdmf.h5:/mesh/hexahedra<"),
              n);
    EXPECT_EQ(count_of(xmf,
                       "Dimensions=\"120 3\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">gas.xdmf.h5:/mesh/points<"),
              n);
    // blocked and the three fields, cell data.
    EXPECT_EQ(count_of(xmf, "Center=\"Cell\""), 4 * n);
    EXPECT_EQ(count_of(xmf,
                       "Dimensions=\"60\" NumberType=\"UInt\" Precision=\"1\" "
                       "Format=\"HDF\">gas.xdmf.h5:/mesh/blocked<"),
              n);
    EXPECT_EQ(count_of(xmf, "<Attribute Name=\"velocity\" AttributeType=\"Vector\""), n);
    EXPECT_EQ(count_of(xmf,
                       "Dimensions=\"60 3\" NumberType=\"Float\" Precision=\"8\" "
                       "Format=\"HDF\">gas.xdmf.h5:/frame_" +
                           std::to_string(t) + "/velocity<"),
              1U);
    EXPECT_EQ(count_of(xmf, "HyperSlab"), 0U);
    EXPECT_EQ(count_of(xmf, dir.path()), 0U) << "absolute path in the XDMF";
    expect_well_formed_xml(path);
  }
  writer.close();

  H5In index(dir.file("gas.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  const hid_t x = index.get();
  // Corner (i, j, k) is point i + 6 (j + 5 k), at lower + (i, j, k) * spacing.
  const auto points = read_doubles(x, "/mesh/points");
  ASSERT_EQ(points.size(), 360U);
  const std::size_t p = 2 + 6 * (3 + 5 * 1);
  EXPECT_DOUBLE_EQ(points[3 * p + 0], -0.1 + 2 * 0.01);
  EXPECT_DOUBLE_EQ(points[3 * p + 1], 0.2 + 3 * 0.02);
  EXPECT_DOUBLE_EQ(points[3 * p + 2], 0.3 + 1 * 0.03);
  // Cell (4, 1, 2) = 4 + 5 (1 + 4 * 2) = 49: its lower face counter-clockwise from above,
  // then the upper face.
  const auto hexahedra = read_u64(x, "/mesh/hexahedra");
  ASSERT_EQ(hexahedra.size(), 480U);
  const auto corner = [](std::uint64_t i, std::uint64_t j, std::uint64_t k) {
    return i + 6 * (j + 5 * k);
  };
  const std::ptrdiff_t cell = 49;
  EXPECT_EQ(
      std::vector<std::uint64_t>(hexahedra.begin() + 8 * cell, hexahedra.begin() + 8 * (cell + 1)),
      (std::vector<std::uint64_t>{corner(4, 1, 2), corner(5, 1, 2), corner(5, 2, 2),
                                  corner(4, 2, 2), corner(4, 1, 3), corner(5, 1, 3),
                                  corner(5, 2, 3), corner(4, 2, 3)}));
  EXPECT_EQ(read_rows<std::uint8_t>(x, "/mesh/blocked", H5T_NATIVE_UINT8), some_blocked());
  const auto fields = gas_fields();
  for (std::uint64_t t = 0; t < 3; ++t) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string name = "/frame_" + std::to_string(t) + "/" + fields[i].name;
      EXPECT_EQ(read_doubles(x, name), grid_data(t, i, fields[i].components)) << name;
      EXPECT_EQ(extent(x, name).size(), fields[i].components == 3 ? 2U : 1U) << name;
    }
  }
  // The run file holds the mask too.
  H5In run(dir.file("gas.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(extent(run.get(), "/blocked"), (std::vector<hsize_t>{3, 4, 5}));
  EXPECT_EQ(read_rows<std::uint8_t>(run.get(), "/blocked", H5T_NATIVE_UINT8), some_blocked());
}

TEST(GridWriter, SinglePrecisionAndCompressionOptions) {
  TempDir dir;
  {
    GridWriter writer(dir.path(), "gas", kCells, kLower, kSpacing, gas_fields(), {}, {true, 1});
    for (std::uint64_t t = 0; t < 2; ++t) {
      const auto data = grid_frame(t);
      writer.write(0.5 * static_cast<double>(t), t, spans(data));
    }
  }
  H5In in(dir.file("gas.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(in.ok());
  const std::vector<H5Z_filter_t> shuffle_deflate{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE};
  const auto fields = gas_fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string name = "/fields/" + fields[i].name;
    EXPECT_EQ(storage_of(in.get(), name), std::make_pair(std::size_t{4}, shuffle_deflate)) << name;
    EXPECT_EQ(read_doubles(in.get(), name, 1, 1), as_float(grid_data(1, i, fields[i].components)))
        << name;
  }
  EXPECT_EQ(count_of(slurp(dir.file("gas.xmf")), "NumberType=\"Float\" Precision=\"4\""), 2U * 3U);
  H5In index(dir.file("gas.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(read_doubles(index.get(), "/frame_1/velocity"), as_float(grid_data(1, 1, 3)));
  EXPECT_THROW(
      GridWriter(dir.path(), "bad", kCells, kLower, kSpacing, gas_fields(), {}, {true, 12}),
      std::invalid_argument);
}

TEST(GridWriter, WrongSizesThrowNamingTheField) {
  TempDir dir;
  GridWriter writer(dir.path(), "gas", kCells, kLower, kSpacing, gas_fields());
  auto data = grid_frame(0);
  try {
    writer.write(0.0, 0, {data[0], data[1]});
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("data has 2 spans"), std::string::npos) << e.what();
  }
  data[1].pop_back();
  try {
    writer.write(0.0, 0, spans(data));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("data[1] ('velocity')"), std::string::npos) << e.what();
  }
  EXPECT_EQ(writer.frames(), 0U);
  const auto good = grid_frame(0);
  writer.write(0.0, 0, spans(good));
  EXPECT_EQ(writer.frames(), 1U);
}

TEST(GridWriter, RejectsBadGrids) {
  TempDir dir;
  const auto make = [&](std::array<std::size_t, 3> cells, std::array<double, 3> spacing,
                        std::vector<GridField> fields) {
    GridWriter w(dir.path(), "gas", cells, kLower, spacing, std::move(fields));
  };
  EXPECT_THROW(make({0, 4, 3}, kSpacing, gas_fields()), std::invalid_argument);
  EXPECT_THROW(make(kCells, {0.01, 0.0, 0.03}, gas_fields()), std::invalid_argument);
  EXPECT_THROW(make(kCells, {0.01, -1.0, 0.03}, gas_fields()), std::invalid_argument);
  EXPECT_THROW(make(kCells, kSpacing, {{"v", "", "", 2}}), std::invalid_argument);
  EXPECT_THROW(make(kCells, kSpacing, {{"p", "", "", 1}, {"p", "", "", 1}}), std::invalid_argument);
  EXPECT_THROW(make(kCells, kSpacing, {{"a/b", "", "", 1}}), std::invalid_argument);
  try {
    GridWriter w(dir.path(), "gas", kCells, kLower, kSpacing, gas_fields(),
                 std::vector<std::uint8_t>(59, 0));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("blocked has 59 values, expected one per cell = 60"),
              std::string::npos)
        << e.what();
  }
}

TEST(GridWriter, UnwritableDirectoryThrowsIoErrorNamingThePath) {
  TempDir dir;
  const std::string blocker = dir.file("not_a_dir");
  std::ofstream(blocker) << "x";
  const std::string bad = blocker + "/sub";
  try {
    GridWriter writer(bad, "gas", kCells, kLower, kSpacing, gas_fields());
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + "/gas.h5"), std::string::npos) << e.what();
  }
}

TEST(GridWriter, SigkillLeavesAFileWithEveryFlushedFrame) {
  TempDir dir;
  const std::string h5 = dir.file("gas.h5");
  Channel ch;
  const pid_t pid = spawn([&] {
    ch.child_side();
    GridWriter writer(dir.path(), "gas", kCells, kLower, kSpacing, gas_fields());
    for (std::uint64_t t = 0; t < 100000; ++t) {
      const auto data = grid_frame(t);
      writer.write(0.5 * static_cast<double>(t), t, spans(data));
      send(ch.to_parent[1], 'F');
    }
    return 0;
  });
  ASSERT_GT(pid, 0);
  ch.parent_side();
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(receive(ch.to_parent[0]), 'F');
  }
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
  std::uint64_t reported = 5;
  while (receive(ch.to_parent[0], 0) == 'F') {
    ++reported;
  }

  H5In in(h5, kSwmrRead);
  ASSERT_TRUE(in.ok());
  const hsize_t complete = complete_frames(in.get(), {"/frames/time", "/frames/step"});
  EXPECT_GE(complete, reported);
  const auto fields = gas_fields();
  for (std::uint64_t t = 0; t < complete; ++t) {
    EXPECT_EQ(read_doubles(in.get(), "/frames/time", t, 1).at(0), 0.5 * static_cast<double>(t));
    for (std::size_t i = 0; i < fields.size(); ++i) {
      EXPECT_EQ(read_doubles(in.get(), "/fields/" + fields[i].name, t, 1),
                grid_data(t, i, fields[i].components))
          << "frame " << t << " field " << fields[i].name;
    }
  }
  const std::string xmf = slurp(dir.file("gas.xmf"));
  EXPECT_GE(count_of(xmf, "<Grid Name=\"frame_"), reported);
  EXPECT_LE(count_of(xmf, "<Grid Name=\"frame_"), complete);
  EXPECT_FALSE(fs::exists(dir.file("gas.xdmf.h5")));

  // Recovered: the index and an .xmf of exactly the complete frames.
  in.close();
  wurster::io::clear_write_flags(h5);
  wurster::io::rebuild_reader_index(h5);
  EXPECT_EQ(count_of(slurp(dir.file("gas.xmf")), "<Grid Name=\"frame_"), complete);
  H5In index(dir.file("gas.xdmf.h5"), H5F_ACC_RDONLY);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(read_rows<std::uint8_t>(index.get(), "/mesh/blocked", H5T_NATIVE_UINT8),
            std::vector<std::uint8_t>(60, 0))
      << "no mask given: no cell blocked";
  const std::string last = "/frame_" + std::to_string(complete - 1) + "/velocity";
  EXPECT_EQ(read_doubles(index.get(), last), grid_data(complete - 1, 1, 3));
}

}  // namespace
