#include "wurster/coupler/run_output.hpp"

#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/sysmacros.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "wurster/coupler/coating.hpp"
#include "wurster/coupler/run_failure.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace wurster::coupler {

namespace {

// The file system `dir` lies on, as "SOURCE (mounted on POINT)", from /proc/self/mountinfo
// (proc(5): field 3 is major:minor, field 5 the mount point, the source follows " - TYPE").
std::string device_of(const std::string& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return "the disk of " + dir;
  const std::string id = std::to_string(major(st.st_dev)) + ":" + std::to_string(minor(st.st_dev));
  std::ifstream in("/proc/self/mountinfo");
  std::string found;
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::string mount_id, parent, dev, root, point;
    f >> mount_id >> parent >> dev >> root >> point;
    const auto dash = line.find(" - ");
    if (dev != id || dash == std::string::npos) continue;
    std::istringstream tail(line.substr(dash + 3));
    std::string type, source;
    tail >> type >> source;
    found = source + " (" + type + ", mounted on " + point + ")";  // the last mount wins
  }
  return found.empty() ? "the disk of " + dir : found;
}

// run.output.fields: indices of the declared arrays ("<prefix><name>") it selects. A
// declared name that runconfig does not list is a programming error.
template <class T, class Name>
std::vector<std::size_t> kept_outputs(const config::Config& cfg, const std::string& prefix,
                                      const std::vector<T>& declared, Name name) {
  const auto& known = runconfig::optional_output_arrays();
  const std::set<std::string> chosen = runconfig::output_selection(cfg);
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < declared.size(); ++i) {
    const std::string full = prefix + name(declared[i]);
    if (std::find(known.begin(), known.end(), full) == known.end()) {
      throw std::logic_error("coupler: output array " + full +
                             " is missing from runconfig::optional_output_arrays");
    }
    if (chosen.count(full) != 0) {
      kept.push_back(i);
    }
  }
  return kept;
}

template <class T>
std::vector<T> select(const std::vector<T>& all, const std::vector<std::size_t>& kept) {
  std::vector<T> out;
  out.reserve(kept.size());
  for (const std::size_t i : kept) {
    out.push_back(all[i]);
  }
  return out;
}

std::string in_run(const std::string& run_dir, const char* name) {
  return (std::filesystem::path(run_dir) / name).string();
}

}  // namespace

std::string output_failure(const std::string& run_dir, const char* file, std::uint64_t frame,
                           double time, std::uint64_t step, const std::string& what) {
  struct statvfs vfs {};
  const bool no_space = what.find(std::strerror(ENOSPC)) != std::string::npos ||
                        (::statvfs(run_dir.c_str(), &vfs) == 0 && vfs.f_bavail == 0);
  std::ostringstream os;
  os << "frame " << frame << " (t = " << time << " s) to " << file;
  const std::string frame_text = os.str();
  os.str("");
  if (no_space) {
    os << "no space left on " << device_of(run_dir) << " while writing " << frame_text
       << " at step " << step << "; the " << frame << " frames before it are readable";
  } else {
    os << "cannot write " << frame_text << " at step " << step << ": " << what;
  }
  return os.str();
}

RunOutput::RunOutput(const config::Config& cfg, std::string run_dir, bool gas_balance,
                     v1::DryingReport drying, std::function<void(const std::string&)> status)
    : cfg_(cfg),
      run_dir_(std::move(run_dir)),
      status_(std::move(status)),
      drying_(std::move(drying)),
      balances_(BalanceOptions::from(cfg, drying_), gas_balance, in_run(run_dir_, "balances.csv")),
      gas_interval_(cfg.get_double("run.output.gas_interval")),
      gas_slack_(1e-9 * cfg.get_double("run.coupling_dt")) {}

RunOutput::~RunOutput() = default;

void RunOutput::open(const CouplingGrid& grid, std::span<const std::uint8_t> open_cells,
                     const OutputMarks* resume, std::uint64_t step) {
  grid_ = &grid;
  std::vector<io::ExtraField> extras;
  if (cfg_.get_bool("drying.enabled")) {
    extras.push_back({"temperature", "K", "pellet temperature (drying-node)"});
    extras.push_back({"liquid_mass", "kg", "solvent on the pellet (drying-node)"});
    extras.push_back({"coating_mass", "kg", "deposited polymer, the coating (drying-node)"});
    extras.push_back({"film_thickness", "m", "film (solvent + polymer) thickness (drying-node)"});
  }
  extras_kept_ =
      kept_outputs(cfg_, "particles.", extras, [](const io::ExtraField& e) { return e.name; });
  extras = select(extras, extras_kept_);
  if (resume) {
    frames_ = resume->frames;
    coating_start_ = resume->coating_start;
    exchange_csv_ = cut_csv(in_run(run_dir_, "exchange.csv"), resume->exchange_bytes, step, 17);
    balances_.resume(resume->balances_bytes, step);
    coating_csv_ = cut_csv(in_run(run_dir_, "coating.csv"), resume->coating_bytes, step, 10);
  }
  const io::OutputOptions storage{cfg_.get_string("run.output.precision") == "single",
                                  static_cast<int>(cfg_.get_int("run.output.compression")),
                                  cfg_.get_bool("run.output.particle_velocity")};
  particles_ =
      resume
          ? std::make_unique<io::ParticleWriter>(
                run_dir_, "particles", extras, io::ParticleWriter::Resume{resume->particle_frames})
          : std::make_unique<io::ParticleWriter>(run_dir_, "particles", extras, storage);
  const auto& n3 = grid.cells();
  const std::array<std::size_t, 3> cells{n3[0], n3[1], n3[2]};
  const std::array<double, 3> lower{grid.lower()[0], grid.lower()[1], grid.lower()[2]};
  const std::array<double, 3> h{grid.spacing()[0], grid.spacing()[1], grid.spacing()[2]};
  std::vector<io::GridField> fields{
      {"velocity", "m/s", "interstitial gas velocity (cfd-node)", 3},
      {"pressure_gradient", "Pa/m", "gas pressure gradient (cfd-node)", 3},
      {"gas_fraction", "", "gas volume fraction mapped from the particles (coupler)", 1},
      {"temperature", "K", "gas temperature (cfd-node)", 1},
      {"vapour_fraction", "", "vapour mass fraction of the gas (cfd-node)", 1}};
  gas_kept_ = kept_outputs(cfg_, "gas.", fields, [](const io::GridField& g) { return g.name; });
  fields = select(fields, gas_kept_);
  // cfd-node's solid cells (its Ready fields), marked in the gas output.
  std::vector<std::uint8_t> blocked(open_cells.size());
  for (std::size_t c = 0; c < open_cells.size(); ++c) blocked[c] = open_cells[c] ? 0 : 1;
  gas_ = resume
             ? std::make_unique<io::GridWriter>(run_dir_, "gas", cells, lower, h, std::move(fields),
                                                io::GridWriter::Resume{resume->gas_frames})
             : std::make_unique<io::GridWriter>(run_dir_, "gas", cells, lower, h, std::move(fields),
                                                blocked, storage);
}

OutputMarks RunOutput::marks() const {
  OutputMarks m;
  m.frames = frames_;
  m.particle_frames = particles_->frames();
  m.gas_frames = gas_->frames();
  m.exchange_bytes = file_bytes(in_run(run_dir_, "exchange.csv"));
  m.balances_bytes = balances_.stream() ? file_bytes(in_run(run_dir_, "balances.csv")) : 0;
  m.coating_bytes = coating_csv_ ? file_bytes(in_run(run_dir_, "coating.csv")) : 0;
  m.coating_start = coating_start_;
  return m;
}

// Every file of the frame; frames written before stay readable: each was flushed, the .xmf
// lists only those, and the launcher clears the .h5 write marks after the run stops.
void RunOutput::write_frame(const FrameState& s) {
  const char* file = "balances.csv";
  std::string balance_failure;
  try {
    // An ofstream only sets its failbit; errno still holds the write's error.
    auto check = [&](const std::ofstream* csv) {
      if (csv != nullptr && !*csv) {
        throw std::runtime_error(std::string("cannot write ") + file + ": " + std::strerror(errno));
      }
    };
    for (const auto& m :
         balances_.write(s.time, s.step, frames_written_, s.drying, s.gas, balance_failure)) {
      std::cerr << "[coupler] warning: " << m << "\n";
      status_("warning message=" + m);
    }
    check(balances_.stream());
    file = "coating.csv";
    write_coating(s);
    check(coating_csv_.get());
    file = "exchange.csv";
    write_exchange(s);
    check(exchange_csv_.get());
    write_files(s, file);
  } catch (const std::exception& e) {
    throw RunFailure{"coupler", s.step,
                     output_failure(run_dir_, file, frames_, s.time, s.step, e.what()), kFailure};
  }
  ++frames_written_;
  if (!balance_failure.empty()) {
    // After the frame: the run stops with this frame and its balances.csv row on disk.
    throw RunFailure{"coupler", s.step, balance_failure, kFailure};
  }
  ++frames_;
}

void RunOutput::write_files(const FrameState& s, const char*& file) {
  file = "particles.h5";
  const auto& p = s.particles;
  io::ParticleFrame f;
  f.time = s.time;
  f.step = s.step;
  const auto n = static_cast<std::size_t>(p.count());
  f.id = {p.id().data(), n};
  f.position = {p.position().data(), 3 * n};
  f.velocity = {p.velocity().data(), 3 * n};
  f.diameter = {p.diameter().data(), n};
  std::vector<std::vector<double>> columns;
  if (cfg_.get_bool("drying.enabled")) {
    // Drying state is keyed by id; align it with the particle order. Before the first
    // drying step (frame 0) the columns hold the initial temperature and zeros.
    const auto& d = s.drying;
    std::map<std::uint64_t, int> row_of;
    for (int i = 0; i < d.id_size(); ++i) {
      row_of[d.id(i)] = i;
    }
    const double t_init = drying_.initial_temperature();
    const google::protobuf::RepeatedField<double>* src[] = {&d.temperature(), &d.liquid_mass(),
                                                            &d.coating_mass(), &d.film_thickness()};
    columns.assign(4, std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i) {
      const auto it = row_of.find(p.id(static_cast<int>(i)));
      for (std::size_t c = 0; c < 4; ++c) {
        const bool have = it != row_of.end() && src[c]->size() > it->second;
        columns[c][i] = have ? src[c]->Get(it->second) : (c == 0 ? t_init : 0.0);
      }
    }
    for (const std::size_t c : extras_kept_) {
      f.extras.emplace_back(columns[c]);
    }
  }
  particles_->write(f);
  // run.output.gas_interval: a gas frame with the first particle frame at or after each of
  // its multiples (counted from the frames gas.h5 holds, so a restart keeps the schedule).
  const double gas_due = static_cast<double>(gas_->frames()) * gas_interval_ - gas_slack_;
  if (gas_interval_ <= 0.0 || s.time >= gas_due) {
    file = "gas.h5";
    write_gas(s);
  }
}

// Gas fields on the coupling grid, as the cfd-node reported them, plus the gas fraction
// the coupler mapped: gas.h5 + gas.xmf beside the particles.
void RunOutput::write_gas(const FrameState& s) {
  auto span_of = [](const google::protobuf::RepeatedField<double>& f) {
    return std::span<const double>(f.data(), static_cast<std::size_t>(f.size()));
  };
  const std::vector<std::span<const double>> all{
      span_of(s.gas.velocity()), span_of(s.gas.pressure_gradient()), s.gas_fraction,
      span_of(s.gas.temperature()), span_of(s.gas.vapour_fraction())};
  gas_->write(s.time, s.step, select(all, gas_kept_));
}

// Newton's third law, per output frame: drag on the particles against the momentum the
// gas gives up through the cell terms (equal to round-off with coupling.interpolation =
// mapping; trilinear interpolation of u makes them differ by the interpolation error).
void RunOutput::write_exchange(const FrameState& s) {
  if (!exchange_csv_) {
    exchange_csv_ = std::make_unique<std::ofstream>(in_run(run_dir_, "exchange.csv"));
    *exchange_csv_ << "time_s,drag_on_particles_x_N,drag_on_particles_y_N,"
                      "drag_on_particles_z_N,from_gas_x_N,from_gas_y_N,from_gas_z_N\n";
    exchange_csv_->precision(17);
  }
  const auto& m = s.third_law;
  *exchange_csv_ << s.time << ',' << m.on_particles[0] << ',' << m.on_particles[1] << ','
                 << m.on_particles[2] << ',' << m.from_gas[0] << ',' << m.from_gas[1] << ','
                 << m.from_gas[2] << '\n';
  exchange_csv_->flush();
  // Checked in every run, said once: a gap above 1 % of the drag is not round-off (1e-15
  // with mapping weights) nor the error of interpolating a smooth gas field, but the
  // trilinear stencil reaching across walls (5 % in the coaters: docs/coupler.md, "The
  // gas at a pellet").
  double scale = 0.0, gap = 0.0;
  for (int j = 0; j < 3; ++j) {
    scale = std::max(scale, std::abs(m.from_gas[j]));
    gap = std::max(gap, std::abs(m.on_particles[j] - m.from_gas[j]));
  }
  if (!third_law_warned_ && scale > 1e-12 && gap > 0.01 * scale) {
    third_law_warned_ = true;
    std::ostringstream msg;
    msg.precision(3);
    msg << "t = " << s.time << " s: the particles got drag differing by " << 100.0 * gap / scale
        << " % of it from the momentum the gas gave up (exchange.csv, Newton's third law; "
           "said once per run); coupling.interpolation is '"
        << cfg_.get_string("coupling.interpolation")
        << "': 'mapping' makes the two equal (docs/coupler.md, the gas at a pellet)";
    std::cerr << "[coupler] warning: " << msg.str() << "\n";
    status_("warning message=" + msg.str());
  }
}

// Coating per size class (coating.hpp) at every output frame: coating.csv. Growth rate of
// the mean dry thickness since the first frame and its ratio to the smallest class's.
void RunOutput::write_coating(const FrameState& s) {
  // Only a model that grows a coating reports its density (DryingReport.coating_density).
  if (!cfg_.get_bool("drying.enabled") || !(drying_.coating_density() > 0.0)) return;
  if (!coating_csv_) {
    coating_csv_ = std::make_unique<std::ofstream>(in_run(run_dir_, "coating.csv"));
    *coating_csv_ << "time_s,class,diameter_min_m,diameter_max_m,count,coating_mass_mean_kg,"
                     "thickness_mean_m,thickness_std_m,thickness_cv,growth_rate_m_s,"
                     "growth_rate_ratio\n";
    coating_csv_->precision(10);
  }
  // Coating by particle id from the last DryingState (zero before the first).
  const auto& drying = s.drying;
  std::map<std::uint64_t, double> by_id;
  for (int i = 0; i < drying.id_size() && i < drying.coating_mass_size(); ++i) {
    by_id[drying.id(i)] = drying.coating_mass(i);
  }
  const auto n = static_cast<std::size_t>(s.particles.count());
  std::vector<double> d(n), mc(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = s.particles.diameter(static_cast<int>(i));
    const auto it = by_id.find(s.particles.id(static_cast<int>(i)));
    if (it != by_id.end()) mc[i] = it->second;
  }
  if (n == 0 || drying.id_size() == 0) return;  // no drying state before the first step
  const auto& edges = drying_.coating_class_edge();
  const auto cls = coating_classes(d, mc, drying_.coating_density(),
                                   {edges.data(), static_cast<std::size_t>(edges.size())});
  std::vector<double> rate(cls.size(), 0.0);
  const double time = s.time;
  for (std::size_t k = 0; k < cls.size(); ++k) {
    auto [it, fresh] = coating_start_.try_emplace(k, time, cls[k].thickness_mean);
    if (!fresh && time > it->second.first) {
      rate[k] = (cls[k].thickness_mean - it->second.second) / (time - it->second.first);
    }
  }
  for (std::size_t k = 0; k < cls.size(); ++k) {
    const auto& c = cls[k];
    *coating_csv_ << time << ',' << k << ',' << c.diameter_min << ',' << c.diameter_max << ','
                  << c.count << ',' << c.coating_mass_mean << ',' << c.thickness_mean << ','
                  << c.thickness_std << ',' << c.thickness_cv << ',' << rate[k] << ','
                  << (rate[0] != 0.0 ? rate[k] / rate[0] : 0.0) << '\n';
  }
  coating_csv_->flush();
}

void RunOutput::close() {
  if (particles_) particles_->close();
  if (gas_) gas_->close();
}

void RunOutput::close_quietly() noexcept {
  for (const auto& close : {std::function<void()>([&] {
                              if (particles_) particles_->close();
                            }),
                            std::function<void()>([&] {
                              if (gas_) gas_->close();
                            })}) {
    try {
      close();
    } catch (const std::exception& e) {
      std::cerr << "[coupler] closing the output after the failure: " << e.what() << "\n";
    }
  }
}

}  // namespace wurster::coupler
