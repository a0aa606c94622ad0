// DEM state files (bed_file.hpp): a run saved and restored continues bitwise as if it had
// not stopped; without the springs it would not (so the comparison can fail); bad files
// and solvers that do not fit are refused with messages naming the cause.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <random>

#include "wurster/dem/bed_file.hpp"
#include "wurster/dem/dem_node.hpp"
#include "wurster/dem/dem_solver.hpp"
#include "wurster/runconfig/run_schema.hpp"

using Eigen::Vector3d;
using wurster::dem::DemSettings;
using wurster::dem::DemSolver;
using wurster::dem::DemState;
using wurster::dem::RollingModel;

namespace {

// A box of floor and side walls with a jittered 10 x 10 x 10 lattice (2.1 mm) of 1.75-2.05 mm
// spheres with random velocities up to ~1 m/s: many particle and wall contacts, sliding and rolling
// (epsd).
DemSettings box_settings(int threads) {
  DemSettings s;
  s.particle = {1e7, 0.3, false};
  s.law.models.rolling = wurster::dem::EpsdRolling::kId;
  s.particle_particle = {0.85, 0.38, 0.2};
  s.particle_wall = {0.6, 0.6, 0.2};
  s.floor = {true, 0.0};
  s.box = {true, Vector3d(-0.0115, -0.0115, 0), Vector3d(0.0115, 0.0115, 0)};
  s.threads = threads;
  return s;
}

void fill(DemSolver& dem) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uint64_t id = 100;
  for (int k = 0; k < 10; ++k) {
    for (int j = 0; j < 10; ++j) {
      for (int i = 0; i < 10; ++i) {
        const Vector3d x = 2.1e-3 * Vector3d(i - 4.5, j - 4.5, k + 0.6) +
                           5e-5 * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        dem.add_particle(id, x, Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 1.0),
                         1.75e-3 + 3.0e-4 * u(rng), 1500);
        id += 3;
      }
    }
  }
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "_" + std::to_string(::getpid()) + ".h5"))
      .string();
}

std::size_t differing(const DemSolver& a, const DemSolver& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    n += a.ids()[i] != b.ids()[i] || a.positions()[i] != b.positions()[i] ||
         a.velocities()[i] != b.velocities()[i] ||
         a.angular_velocities()[i] != b.angular_velocities()[i];
  }
  return n;
}

}  // namespace

TEST(DemState, SavedAndRestoredRunContinuesBitwise) {
  const double dt = 2e-6;
  DemSolver whole(box_settings(1));
  fill(whole);
  whole.advance(dt, 2000);
  // The same run stopped half-way, saved, loaded into a new solver (2 threads) and resumed.
  DemSolver first(box_settings(1));
  fill(first);
  first.advance(dt, 1000);
  const auto path = temp_path("dem_state");
  wurster::dem::save_bed_file(path, first, 42);
  const DemState saved = first.state();
  std::printf("[State] %zu pair springs, %zu wall springs\n", saved.pairs.size(),
              saved.walls.size());
  // The state is worth testing: springs of particle and wall contacts (a granular gas, so
  // some 10 % of the pellets touch at one moment; the control below shows they matter).
  EXPECT_GT(saved.pairs.size(), 50u);
  EXPECT_GT(saved.walls.size(), 10u);
  DemSolver resumed(box_settings(2));
  EXPECT_EQ(wurster::dem::load_bed_file(path, resumed), 42u);
  EXPECT_EQ(resumed.time(), first.time());
  resumed.advance(dt, 1000);
  EXPECT_EQ(differing(whole, resumed), 0u);
  // Control: the same restart without the springs (what a positions-and-velocities bed
  // gives) ends elsewhere, so the comparison above can fail.
  DemState bare = saved;
  bare.pairs.clear();
  bare.walls.clear();
  DemSolver no_springs(box_settings(1));
  no_springs.restore(bare);
  no_springs.advance(dt, 1000);
  EXPECT_GT(differing(whole, no_springs), 100u);
  std::filesystem::remove(path);
}

TEST(DemState, FileRoundTripKeepsEveryField) {
  DemSolver dem(box_settings(1));
  fill(dem);
  dem.advance(2e-6, 1000);
  const auto path = temp_path("dem_state_rt");
  wurster::dem::save_bed_file(path, dem, 7);
  EXPECT_TRUE(wurster::dem::is_state_file(path));
  const DemState a = dem.state();
  const DemState b = wurster::dem::read_state_file(path);
  EXPECT_EQ(b.step, 7u);
  EXPECT_EQ(b.time, a.time);
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.position, a.position);
  EXPECT_EQ(b.velocity, a.velocity);
  EXPECT_EQ(b.angular_velocity, a.angular_velocity);
  EXPECT_EQ(b.diameter, a.diameter);
  EXPECT_EQ(b.density, a.density);
  EXPECT_EQ(b.force, a.force);
  EXPECT_EQ(b.torque, a.torque);
  EXPECT_EQ(b.wall_force, a.wall_force);
  EXPECT_EQ(b.wall_names, a.wall_names);
  ASSERT_EQ(b.pairs.size(), a.pairs.size());
  for (std::size_t k = 0; k < a.pairs.size(); ++k) {
    EXPECT_EQ(b.pairs[k].id_a, a.pairs[k].id_a);
    EXPECT_EQ(b.pairs[k].id_b, a.pairs[k].id_b);
    EXPECT_EQ(b.pairs[k].shear, a.pairs[k].shear);
    EXPECT_EQ(b.pairs[k].rolling, a.pairs[k].rolling);
  }
  ASSERT_EQ(b.walls.size(), a.walls.size());
  for (std::size_t k = 0; k < a.walls.size(); ++k) {
    EXPECT_EQ(b.walls[k].id, a.walls[k].id);
    EXPECT_EQ(b.walls[k].wall, a.walls[k].wall);
    EXPECT_EQ(b.walls[k].part, a.walls[k].part);
    EXPECT_EQ(b.walls[k].shear, a.walls[k].shear);
  }
  EXPECT_EQ(b.particle_particle.restitution, 0.85);
  EXPECT_EQ(b.models.rolling, wurster::dem::EpsdRolling::kId);
  // No temporary file is left next to it.
  std::size_t others = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    others += e.path().string().rfind(path + ".tmp", 0) == 0;
  }
  EXPECT_EQ(others, 0u);
  std::filesystem::remove(path);
}

TEST(DemState, MismatchesAndBadFilesAreRefusedWithTheCause) {
  DemSolver dem(box_settings(1));
  fill(dem);
  dem.advance(2e-6, 200);
  const auto path = temp_path("dem_state_bad");
  wurster::dem::save_bed_file(path, dem, 1);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  // Other walls: the wall springs would attach to the wrong surfaces.
  DemSettings no_box = box_settings(1);
  no_box.box.enabled = false;
  DemSolver other(no_box);
  EXPECT_NE(message([&] { (void)wurster::dem::load_bed_file(path, other); })
                .find("its walls [floor, box_x_lower, box_x_upper, box_y_lower, box_y_upper] are "
                      "not this solver's walls [floor]"),
            std::string::npos);
  // A solver that has particles gets them replaced.
  dem.advance(2e-6, 10);
  (void)wurster::dem::load_bed_file(path, dem);
  EXPECT_EQ(dem.positions(), wurster::dem::read_state_file(path).position);
  EXPECT_NE(message([] {
              (void)wurster::dem::read_state_file("/nonexistent/state.h5");
            }).find("DEM state file /nonexistent/state.h5: cannot open"),
            std::string::npos);
  std::filesystem::remove(path);
}

TEST(DemState, BedFileInsertionRestoresSpinAndSprings) {
  // dem.insertion.bed_file with a state file: the bed comes back with its angular
  // velocities and springs (and starts the new run at t = 0).
  const auto cfg_text = [](const std::string& insertion) {
    return "dem: {floor: {enabled: true}, box: {enabled: true, lower: [-0.0115, -0.0115, 0.0],"
           " upper: [0.0115, 0.0115, 0.0]}, contact: {rolling: epsd},\n"
           " insertion: " +
           insertion + "}\n";
  };
  auto parse = [](const std::string& yaml) {
    auto cfg = wurster::runconfig::parse_run_config(yaml, "test.yaml");
    wurster::runconfig::check_cross_keys(cfg);
    return cfg;
  };
  auto src = wurster::dem::make_solver(parse(cfg_text(
      "{model: fill, seed: 3, velocity: [0.0, 0.0, -0.5], fill: {region: box, box: {lower: "
      "[-0.011, -0.011, 0.0], upper: [0.011, 0.011, 0.02]}, target: count, count: 800}}")));
  src->advance(2e-6, 5000);
  const auto path = temp_path("dem_state_bed");
  wurster::dem::save_bed_file(path, *src, 0);
  const auto bed = wurster::dem::make_solver(
      parse(cfg_text("{model: bed_file, bed_file: {path: \"" + path + "\"}}")));
  EXPECT_EQ(bed->time(), 0.0);
  ASSERT_EQ(bed->size(), src->size());
  EXPECT_EQ(bed->angular_velocities(), src->angular_velocities());
  const DemState a = src->state(), b = bed->state();
  std::printf("[BedFile] %zu pair springs, %zu wall springs\n", a.pairs.size(), a.walls.size());
  EXPECT_GT(a.pairs.size(), 100u);
  EXPECT_EQ(b.pairs.size(), a.pairs.size());
  EXPECT_EQ(b.walls.size(), a.walls.size());
  std::filesystem::remove(path);
}

TEST(DemNodeProtocol, StateLeavesOutUnchangedPropertiesAndForcesFollowItsOrder) {
  // Protocol version 2: Ready carries everything; a later state whose ids, diameters and
  // densities did not change leaves them out (properties_unchanged), and forces sent with
  // ids_as_last_state apply in the order of that state.
  auto cfg = wurster::runconfig::parse_run_config(
      "run: {coupling_dt: 1.0e-4}\n"
      "dem: {substeps: 10, insertion: {model: lattice, lattice: {count: [2, 2, 1], origin: "
      "[0.0, 0.0, 0.01], spacing: [0.004, 0.004, 0.004]}}}\n",
      "test.yaml");
  wurster::runconfig::check_cross_keys(cfg);
  wurster::dem::DemNode node;
  const auto ready = node.init(cfg);
  ASSERT_EQ(ready.particles().count(), 4u);
  EXPECT_FALSE(ready.particles().properties_unchanged());
  EXPECT_EQ(ready.particles().id_size(), 4);
  EXPECT_EQ(ready.particles().diameter_size(), 4);
  wurster::v1::Envelope req;
  auto* a = req.mutable_dem_advance();
  a->set_dt_dem(1e-5);
  a->set_substeps(10);
  a->set_count(4);
  a->set_ids_as_last_state(true);
  for (int i = 0; i < 4; ++i) {  // an upward force on the third particle of the state only
    for (int d = 0; d < 3; ++d) a->add_force(i == 2 && d == 2 ? 1.0 : 0.0);
  }
  const auto reply = node.handle(req);
  const auto& s = reply.particle_state();
  EXPECT_TRUE(s.properties_unchanged());
  EXPECT_EQ(s.id_size(), 0);
  EXPECT_EQ(s.diameter_size(), 0);
  EXPECT_EQ(s.density_size(), 0);
  ASSERT_EQ(s.velocity_size(), 12);
  // 1 N on a 1.75 mm, 1500 kg/m3 pellet (4.21e-6 kg) for 1e-4 s: +23.8 m/s (g: -1e-3 m/s).
  EXPECT_GT(s.velocity(3 * 2 + 2), 10.0);
  for (int i : {0, 1, 3}) EXPECT_LT(s.velocity(3 * i + 2), 0.0) << i;
  a->set_count(3);
  a->mutable_force()->Truncate(9);
  try {
    (void)node.handle(req);
    FAIL() << "accepted ids_as_last_state with another count";
  } catch (const wurster::node::NodeError& e) {
    EXPECT_EQ(e.field(), "dem_advance.ids_as_last_state");
    EXPECT_NE(std::string(e.what()).find("last state this node sent had 4"), std::string::npos)
        << e.what();
  }
}

// ---- Damaged and hostile bed files (found by fuzz/fuzz_bed.cpp) ------------------------

namespace {

// A small valid state file: two particles, one wall.
std::string small_state_file(const std::string& name) {
  DemState st;
  st.id = {1, 2};
  st.position = {Vector3d(0, 0, 1e-3), Vector3d(2e-3, 0, 1e-3)};
  st.velocity = {Vector3d::Zero(), Vector3d::Zero()};
  st.angular_velocity = st.velocity;
  st.diameter = {1.75e-3, 1.75e-3};
  st.density = {1500.0, 1500.0};
  st.wall_names = {"floor"};
  auto path = temp_path(name);
  wurster::dem::write_state_file(path, st);
  return path;
}

// Replaces attribute `name` of /dem_state by `n` values of `type` from `data`.
void replace_attribute(const std::string& path, const char* name, hid_t type, hsize_t n,
                       const void* data) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t g = H5Gopen2(file, "/dem_state", H5P_DEFAULT);
  H5Adelete(g, name);
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(g, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(H5Awrite(a, type, data), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Gclose(g);
  H5Fclose(file);
}

std::string state_error(const std::string& path) {
  try {
    (void)wurster::dem::read_state_file(path);
  } catch (const wurster::dem::BedFileError& e) {
    return e.what();
  }
  return "(read without an error)";
}

}  // namespace

// H5Aread writes every element: a list of strings overran the buffer sized for one.
TEST(DemState, StringAttributeThatIsAListIsRefused) {
  const auto path = small_state_file("dem_state_string_list");
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 17);
  const char two[] = "wurster-dem-statewurster-dem-state";
  replace_attribute(path, "format", type, 2, two);
  H5Tclose(type);
  EXPECT_NE(state_error(path).find("attribute format is not one fixed-length string"),
            std::string::npos)
      << state_error(path);
  std::filesystem::remove(path);
}

// A wall_count that the names do not back made the reader push up to 2^31 names.
TEST(DemState, WallCountThatTheNamesDoNotBackIsRefused) {
  const auto path = small_state_file("dem_state_wall_count");
  const int count = 1'000'000;
  replace_attribute(path, "wall_count", H5T_NATIVE_INT, 1, &count);
  EXPECT_NE(
      state_error(path).find("wall_count 1000000 does not match wall_names ('floor', 1 name(s))"),
      std::string::npos)
      << state_error(path);
  const int negative = -1;
  replace_attribute(path, "wall_count", H5T_NATIVE_INT, 1, &negative);
  EXPECT_NE(state_error(path).find("wall_count -1 does not match"), std::string::npos);
  std::filesystem::remove(path);
}

namespace {

// A particles.h5 layout (particle_writer.hpp) with one frame of `count` particles from row
// `offset`, and particle datasets that declare 2^41 rows, chunked and never written: a file
// of a few kB that claims 2^41 particles.
std::string claimed_particles_file(const std::string& name, std::uint64_t offset,
                                   std::uint64_t count) {
  auto path = temp_path(name);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  auto dataset = [&](const char* ds_name, hid_t type, int rank, const void* value) {
    const hsize_t rows = value != nullptr ? 1 : hsize_t{1} << 41;
    const std::array<hsize_t, 2> dims{rows, 3}, chunk{64, 3};
    const hid_t space = H5Screate_simple(rank, dims.data(), nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (value == nullptr) H5Pset_chunk(dcpl, rank, chunk.data());
    const hid_t ds = H5Dcreate2(file, ds_name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (value != nullptr) H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, value);
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
  };
  H5Gclose(H5Gcreate2(file, "/frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Gclose(H5Gcreate2(file, "/particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  const double time = 0.0;
  const std::uint64_t step = 0;
  dataset("/frames/time", H5T_NATIVE_DOUBLE, 1, &time);
  dataset("/frames/step", H5T_NATIVE_UINT64, 1, &step);
  dataset("/frames/offset", H5T_NATIVE_UINT64, 1, &offset);
  dataset("/frames/count", H5T_NATIVE_UINT64, 1, &count);
  dataset("/particles/id", H5T_NATIVE_UINT64, 1, nullptr);
  dataset("/particles/position", H5T_NATIVE_DOUBLE, 2, nullptr);
  dataset("/particles/velocity", H5T_NATIVE_DOUBLE, 2, nullptr);
  dataset("/particles/diameter", H5T_NATIVE_DOUBLE, 1, nullptr);
  H5Fclose(file);
  return path;
}

std::string bed_error(const std::string& path) {
  try {
    (void)wurster::dem::read_last_frame(path);
  } catch (const wurster::dem::BedFileError& e) {
    return e.what();
  }
  return "(read without an error)";
}

}  // namespace

// The rows were allocated before being read: 2^40 claimed particles ended in bad_alloc
// (or the OOM killer), not in an error naming the dataset.
TEST(BedFile, FrameLargerThanTheFileIsRefusedBeforeAllocating) {
  const auto path = claimed_particles_file("bed_claimed", 0, std::uint64_t{1} << 40);
  EXPECT_NE(bed_error(path).find("/particles/id: 1099511627776 rows do not fit in the file"),
            std::string::npos)
      << bed_error(path);
  std::filesystem::remove(path);
}

// offset + count wrapped around 2^64 and passed the extent check.
TEST(BedFile, FrameOffsetPastTheEndIsRefusedWithoutWrappingAround) {
  const auto path = claimed_particles_file("bed_offset", ~std::uint64_t{0}, 2);
  EXPECT_NE(bed_error(path).find("/particles/id: has 2199023255552 rows, the frame needs 2 rows "
                                 "from row 18446744073709551615"),
            std::string::npos)
      << bed_error(path);
  std::filesystem::remove(path);
}
