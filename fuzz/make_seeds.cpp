// Writes the generated part of the seed corpus (fuzz/README.md): messages encoded by the
// transport's own encoder (fuzz/corpus/frames/) and bed files written by the project's own
// writers (fuzz/corpus/bed/), so the seeds are what real peers and runs produce; and
// fuzz/config.dict, fuzz_config's dictionary, from the run schema.
//
//   build-fuzz/bin/fuzz_make_seeds fuzz/corpus

#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "frame_input.hpp"
#include "frames.hpp"
#include "wurster/dem/bed_file.hpp"
#include "wurster/messages/protocol.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace fs = std::filesystem;
namespace v1 = wurster::v1;

namespace {

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
  std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
}

v1::Envelope envelope(v1::Role role, const char* name) {
  v1::Envelope env;
  env.set_protocol_version(wurster::messages::kProtocolVersion);
  env.set_sender_role(role);
  env.set_sender_name(name);
  env.set_step(3);
  env.set_time(0.003);
  return env;
}

// `n` particles on a line, 1 mm apart.
void fill_particles(v1::ParticleState& ps, std::uint32_t n) {
  ps.set_count(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    ps.add_id(i + 1);
    for (int c = 0; c < 3; ++c) {
      ps.add_position(c == 0 ? 1e-3 * i : 0.01);
      ps.add_velocity(c == 2 ? -0.1 : 0.0);
      ps.add_angular_velocity(0.0);
    }
    ps.add_diameter(1.75e-3);
    ps.add_density(1500.0);
  }
}

void fill_grid(v1::GridDescriptor& g) {
  for (int c = 0; c < 3; ++c) {
    g.add_lower(-0.05);
    g.add_upper(0.05);
    g.add_cells(2);
  }
}

void frames_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<std::pair<std::string, v1::Envelope>> seeds;
  {
    auto env = envelope(v1::ROLE_DEM, "dem-node");
    auto* h = env.mutable_hello();
    h->set_role(v1::ROLE_DEM);
    h->add_capabilities("wall:plane");
    h->set_host("localhost");
    h->set_pid(1234);
    h->set_rank_count(1);
    env.set_step(0);
    seeds.emplace_back("hello", env);
  }
  {
    auto env = envelope(v1::ROLE_CFD, "cfd-node");
    env.mutable_heartbeat()->set_last_step(2);
    seeds.emplace_back("heartbeat", env);
  }
  {
    auto env = envelope(v1::ROLE_DRYING, "drying-node");
    auto* e = env.mutable_error();
    e->set_code(v1::Error::CODE_BAD_MESSAGE);
    e->set_message("particle_state.diameter has 2 values, expected 3.");
    e->set_field("particle_state.diameter");
    seeds.emplace_back("error", env);
  }
  {
    auto env = envelope(v1::ROLE_DEM, "dem-node");
    fill_particles(*env.mutable_particle_state(), 3);
    seeds.emplace_back("particle_state_small", env);
  }
  {
    // 300 particles: every array has >= kRawThreshold values, so they travel as raw frames.
    auto env = envelope(v1::ROLE_DEM, "dem-node");
    fill_particles(*env.mutable_particle_state(), 300);
    seeds.emplace_back("particle_state_raw", env);
  }
  {
    auto env = envelope(v1::ROLE_DEM, "dem-node");
    fill_particles(*env.mutable_ready()->mutable_particles(), 2);
    seeds.emplace_back("ready_particles", env);
  }
  {
    auto env = envelope(v1::ROLE_COUPLER, "coupler");
    auto* a = env.mutable_dem_advance();
    a->set_dt_dem(1e-5);
    a->set_substeps(10);
    a->set_count(2);
    for (int i = 0; i < 2; ++i) {
      a->add_id(static_cast<std::uint64_t>(i + 1));
      for (int c = 0; c < 3; ++c) a->add_force(c == 2 ? 1e-5 : 0.0);
    }
    seeds.emplace_back("dem_advance", env);
  }
  {
    auto env = envelope(v1::ROLE_CFD, "cfd-node");
    auto* g = env.mutable_gas_fields();
    fill_grid(*g->mutable_grid());
    for (int k = 0; k < 8; ++k) {
      for (int c = 0; c < 3; ++c) {
        g->add_velocity(c == 2 ? 2.0 : 0.0);
        g->add_pressure_gradient(0.0);
      }
      g->add_temperature(333.0);
      g->add_vapour_fraction(0.01);
    }
    g->set_density(1.06);
    g->set_viscosity(2e-5);
    seeds.emplace_back("gas_fields", env);
  }
  for (auto& [name, env] : seeds) {
    auto frames = wurster::transport::detail::encode(env);
    write_file(dir / (name + ".bin"), wurster::fuzz::join_frames(frames));
  }
}

template <class T>
void dataset(hid_t file, const char* name, hid_t type, std::vector<hsize_t> dims,
             const std::vector<T>& values) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0 || H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    throw std::runtime_error(std::string("cannot write ") + name);
  }
  H5Dclose(ds);
  H5Sclose(space);
}

void write_particles_layout(const std::string& path) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot create " + path);
  H5Gclose(H5Gcreate2(file, "/frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Gclose(H5Gcreate2(file, "/particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  dataset(file, "/frames/time", H5T_NATIVE_DOUBLE, {2}, std::vector<double>{0.0, 0.001});
  dataset(file, "/frames/step", H5T_NATIVE_UINT64, {2}, std::vector<std::uint64_t>{0, 1});
  dataset(file, "/frames/offset", H5T_NATIVE_UINT64, {2}, std::vector<std::uint64_t>{0, 3});
  dataset(file, "/frames/count", H5T_NATIVE_UINT64, {2}, std::vector<std::uint64_t>{3, 2});
  dataset(file, "/particles/id", H5T_NATIVE_UINT64, {5}, std::vector<std::uint64_t>{1, 2, 3, 1, 2});
  const std::vector<double> pos{0,    0, 0.01, 0.002, 0,     0.01, 0.004, 0,
                                0.01, 0, 0,    0.009, 0.002, 0,    0.009};
  dataset(file, "/particles/position", H5T_NATIVE_DOUBLE, {5, 3}, pos);
  dataset(file, "/particles/velocity", H5T_NATIVE_DOUBLE, {5, 3}, std::vector<double>(15, -0.1));
  dataset(file, "/particles/diameter", H5T_NATIVE_DOUBLE, {5}, std::vector<double>(5, 1.75e-3));
  H5Fclose(file);
}

void bed_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path tmp = fs::temp_directory_path() / ("wurster-seeds-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  {
    // The layout of a particles.h5 (particle_writer.hpp) as read_last_frame reads it: two
    // frames, three particles then two. Written here with contiguous datasets: the run's
    // writer chunks them for appending, which makes a 4 MB file of mostly empty chunks.
    const fs::path p = tmp / "particles.h5";
    write_particles_layout(p.string());
    std::ifstream in(p, std::ios::binary);
    write_file(dir / "particles.h5", std::string(std::istreambuf_iterator<char>(in), {}));
  }
  {
    // A DEM state file: two particles in contact with each other and one with the floor.
    wurster::dem::DemState st;
    st.time = 0.01;
    st.step = 10;
    st.id = {1, 2};
    st.position = {Eigen::Vector3d(0, 0, 0.0009), Eigen::Vector3d(0.0017, 0, 0.0009)};
    st.velocity = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -0.01)};
    st.angular_velocity = st.velocity;
    st.diameter = {1.75e-3, 1.75e-3};
    st.density = {1500.0, 1500.0};
    st.force = {Eigen::Vector3d(0, 0, -1e-5), Eigen::Vector3d(0, 0, -1e-5)};
    st.torque = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    st.wall_force = st.torque;
    st.position_at_build = st.position;
    st.builds = 1;
    st.pairs.push_back({1, 2, Eigen::Vector3d(1e-7, 0, 0), Eigen::Vector3d::Zero()});
    st.walls.push_back({1, 0, -1, Eigen::Vector3d(0, 1e-7, 0), Eigen::Vector3d::Zero()});
    st.wall_names = {"floor"};
    const fs::path p = tmp / "state.h5";
    wurster::dem::write_state_file(p.string(), st);
    std::ifstream in(p, std::ios::binary);
    write_file(dir / "state.h5", std::string(std::istreambuf_iterator<char>(in), {}));
  }
  fs::remove_all(tmp);
}

// libFuzzer dictionary entries: every key segment as "name: ", every choice name, every
// range bound, and some YAML syntax.
void config_dict(const fs::path& path) {
  std::set<std::string> tokens;
  for (const auto& key : wurster::runconfig::run_schema().keys()) {
    std::size_t start = 0;
    while (start <= key.path.size()) {
      const auto dot = key.path.find('.', start);
      const auto end = dot == std::string::npos ? key.path.size() : dot;
      tokens.insert(key.path.substr(start, end - start) + ": ");
      start = end + 1;
    }
    for (const auto& c : key.choices) tokens.insert(c);
    for (const auto& bound : {key.min, key.max}) {
      if (bound) {
        char text[32];
        std::snprintf(text, sizeof text, "%.17g", *bound);
        tokens.insert(text);
      }
    }
  }
  for (const char* t : {"extends: ", "{",   "}",    "[",        "]",     ", ",   "\n",    "  ",
                        "- ",        "&a ", "*a",   "!!float ", "~",     ".inf", "-.inf", ".nan",
                        "1e308",     "-1",  "0x10", "true",     "false", "null"}) {
    tokens.insert(t);
  }
  std::string out =
      "# fuzz_config's dictionary (libFuzzer -dict), written by fuzz_make_seeds from the run\n"
      "# schema: key segments, choice names, range bounds, some YAML.\n";
  for (const auto& t : tokens) {
    out += '"';
    for (const char ch : t) {
      if (ch == '\n') {
        out += "\\x0a";
      } else {
        if (ch == '"' || ch == '\\') out += '\\';
        out += ch;
      }
    }
    out += "\"\n";
  }
  write_file(path, out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (fuzz/corpus)\n", argv[0]);
    return 2;
  }
  const fs::path root = argv[1];
  frames_seeds(root / "frames");
  bed_seeds(root / "bed");
  config_dict(root.parent_path() / "config.dict");
  return 0;
}
