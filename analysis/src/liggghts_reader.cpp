#include "wurster/analysis/liggghts_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wurster/analysis/errors.hpp"
#include "wurster/analysis/pept_reader.hpp"

namespace wurster::analysis {
namespace {

double number(const std::string& path, std::size_t line, std::size_t column,
              const std::string& name, const std::string& text) {
  double v = 0.0;
  const char* b = text.data();
  const char* e = text.data() + text.size();
  if (b != e && *b == '+') {
    ++b;
  }
  const auto r = std::from_chars(b, e, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) {
    throw ParseError(path, line, column, name, "'" + text + "' is not a number");
  }
  return v;
}

std::size_t read_file(const std::string& path, const LiggghtsParams& params,
                      const std::function<void(const FrameView&)>& on_frame) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot open");
  }
  std::string line;
  std::size_t number_of_line = 0;
  std::size_t frames = 0;
  auto next = [&](const char* what) {
    if (!std::getline(in, line)) {
      throw ParseError(path, number_of_line + 1, 1, "",
                       std::string("unexpected end of file, expected ") + what);
    }
    ++number_of_line;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
  };
  std::vector<std::uint64_t> ids;
  std::vector<double> pos;
  std::vector<double> vel;
  std::vector<double> dia;
  while (std::getline(in, line)) {
    ++number_of_line;
    if (line.empty() || line.find_first_not_of(" \t\r") == std::string::npos) {
      continue;
    }
    if (!line.starts_with("ITEM: TIMESTEP")) {
      throw ParseError(path, number_of_line, 1, "",
                       "expected 'ITEM: TIMESTEP', got '" + line + "'");
    }
    next("the timestep");
    const double step = number(path, number_of_line, 1, "timestep",
                               split_fields(line, ' ').empty() ? "" : split_fields(line, ' ')[0]);
    next("ITEM: NUMBER OF ATOMS");
    if (!line.starts_with("ITEM: NUMBER OF ATOMS")) {
      throw ParseError(path, number_of_line, 1, "", "expected 'ITEM: NUMBER OF ATOMS'");
    }
    next("the number of atoms");
    const auto f0 = split_fields(line, ' ');
    const double nd = number(path, number_of_line, 1, "atoms", f0.empty() ? "" : f0[0]);
    if (nd < 0 || nd != std::floor(nd)) {
      throw ParseError(path, number_of_line, 1, "atoms", "not a count");
    }
    const auto n = static_cast<std::size_t>(nd);
    next("ITEM: BOX BOUNDS");
    if (!line.starts_with("ITEM: BOX BOUNDS")) {
      throw ParseError(path, number_of_line, 1, "", "expected 'ITEM: BOX BOUNDS'");
    }
    for (int k = 0; k < 3; ++k) {
      next("box bounds");
    }
    next("ITEM: ATOMS");
    if (!line.starts_with("ITEM: ATOMS")) {
      throw ParseError(path, number_of_line, 1, "", "expected 'ITEM: ATOMS'");
    }
    auto names = split_fields(line.substr(11), ' ');
    auto col = [&](std::initializer_list<const char*> options) -> int {
      for (const char* o : options) {
        const auto it = std::find(names.begin(), names.end(), o);
        if (it != names.end()) {
          return static_cast<int>(it - names.begin());
        }
      }
      return -1;
    };
    const int cid = col({"id"});
    const int cx[3] = {col({"x", "xu"}), col({"y", "yu"}), col({"z", "zu"})};
    const int cv[3] = {col({"vx"}), col({"vy"}), col({"vz"})};
    const int cr = col({"radius"});
    const int cd = col({"diameter"});
    if (cid < 0 || cx[0] < 0 || cx[1] < 0 || cx[2] < 0) {
      throw ParseError(path, number_of_line, 1, "", "ITEM: ATOMS needs columns id, x, y, z");
    }
    const bool has_v = cv[0] >= 0 && cv[1] >= 0 && cv[2] >= 0;
    ids.resize(n);
    pos.resize(3 * n);
    vel.assign(has_v ? 3 * n : 0, 0.0);
    dia.assign(cr >= 0 || cd >= 0 ? n : 0, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      next("an atom line");
      const auto f = split_fields(line, ' ');
      auto get = [&](int c, const std::string& name) {
        const auto cc = static_cast<std::size_t>(c);
        if (cc >= f.size()) {
          throw ParseError(path, number_of_line, cc + 1, name, "missing");
        }
        return number(path, number_of_line, cc + 1, name, f[cc]);
      };
      const double id = get(cid, "id");
      if (id < 0) {
        throw ParseError(path, number_of_line, static_cast<std::size_t>(cid) + 1, "id",
                         "negative id");
      }
      ids[i] = static_cast<std::uint64_t>(id);
      for (std::size_t k = 0; k < 3; ++k) {
        pos[3 * i + k] = params.length_unit * get(cx[k], names[static_cast<std::size_t>(cx[k])]);
        if (has_v) {
          vel[3 * i + k] = params.length_unit * get(cv[k], names[static_cast<std::size_t>(cv[k])]);
        }
      }
      if (cr >= 0) {
        dia[i] = 2.0 * params.length_unit * get(cr, "radius");
      }
      if (cd >= 0) {
        dia[i] = params.length_unit * get(cd, "diameter");
      }
    }
    FrameView view;
    view.time = step * params.timestep;
    view.id = ids;
    view.position = pos;
    view.velocity = vel;
    view.diameter = dia;
    on_frame(view);
    ++frames;
  }
  return frames;
}

double first_step(const std::string& path) {
  std::ifstream in(path);
  std::string a;
  std::string b;
  std::getline(in, a);
  std::getline(in, b);
  double v = 0.0;
  std::istringstream(b) >> v;
  return v;
}

}  // namespace

bool is_liggghts_dump(const std::string& path) {
  std::ifstream in(path);
  std::string first;
  return in && std::getline(in, first) && first.starts_with("ITEM:");
}

std::size_t read_liggghts(const std::string& path, const LiggghtsParams& params,
                          const std::function<void(const FrameView&)>& on_frame) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(path)) {
    return read_file(path, params, on_frame);
  }
  std::vector<std::pair<double, std::string>> files;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.is_regular_file() && is_liggghts_dump(e.path().string())) {
      files.emplace_back(first_step(e.path().string()), e.path().string());
    }
  }
  if (files.empty()) {
    throw InputError(
        path +
        ": neither a Wurster run directory (no particles.h5) nor a folder of LIGGGHTS dumps");
  }
  std::sort(files.begin(), files.end());
  std::size_t frames = 0;
  for (const auto& f : files) {
    frames += read_file(f.second, params, on_frame);
  }
  return frames;
}

}  // namespace wurster::analysis
