// The mapping-method registry (mapping_registry.hpp): every registered method against its
// own reference (written here from the method's definition, by brute force and without
// the library's shortcuts), the parameter checks, and the config schema built from the
// same table. Adding a method: its file in libs/exchange/src/mappings/, its line in
// register_builtin_mappings, and its entry in reference_table() below.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/coupler/exchange.hpp"
#include "wurster/coupler/mapping_registry.hpp"
#include "wurster/runconfig/run_schema.hpp"

namespace {

using wurster::coupler::builtin_mappings;
using wurster::coupler::CouplingGrid;
using wurster::coupler::MappingParams;
using wurster::coupler::ParticleView;
using Row = std::map<std::size_t, double>;  // cell -> weight

// The cell holding a point of the box, by floor (the upper face belongs to the last cell).
std::size_t cell_of(const CouplingGrid& g, const Eigen::Vector3d& x) {
  std::size_t idx[3];
  for (int d = 0; d < 3; ++d) {
    const double f = std::floor((x[d] - g.lower()[d]) / g.spacing()[d]);
    idx[d] = std::min(static_cast<std::size_t>(std::max(f, 0.0)), g.cells()[d] - 1);
  }
  return idx[0] + g.cells()[0] * (idx[1] + g.cells()[1] * idx[2]);
}

Row normalised(const Row& raw) {
  double total = 0;
  for (const auto& [c, w] : raw) total += w;
  Row out;
  for (const auto& [c, w] : raw) out[c] = w / total;
  return out;
}

// pcm: everything in the cell holding the centre.
Row ref_pcm(const CouplingGrid& g, const Eigen::Vector3d& x, double /*d*/,
            const MappingParams& /*p*/) {
  return {{cell_of(g, x), 1.0}};
}

// divided: the k^3 sub-cube centres of the bounding cube, those inside the sphere, each
// point held inside the box, one equal share per point.
Row ref_divided(const CouplingGrid& g, const Eigen::Vector3d& x, double d, const MappingParams& p) {
  const int k = static_cast<int>(p.at("resolution"));
  const double r = d / 2, h = d / k;
  Row raw;
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) {
      for (int c = 0; c < k; ++c) {
        const Eigen::Vector3d off(-r + (a + 0.5) * h, -r + (b + 0.5) * h, -r + (c + 0.5) * h);
        if (off.squaredNorm() > r * r) continue;
        const Eigen::Vector3d y = (x + off).cwiseMax(g.lower()).cwiseMin(g.upper());
        raw[cell_of(g, y)] += 1.0;
      }
    }
  }
  return normalised(raw);
}

// gaussian: exp(-|c - x|^2 / (2 sigma^2)) over every cell centre within 3 sigma (all cells
// of the grid are tried), the home cell alone when none is that near.
Row ref_gaussian(const CouplingGrid& g, const Eigen::Vector3d& x, double /*d*/,
                 const MappingParams& p) {
  const double s = p.at("sigma");
  Row raw;
  for (std::size_t c = 0; c < g.size(); ++c) {
    const std::size_t i = c % g.cells()[0], j = (c / g.cells()[0]) % g.cells()[1],
                      k = c / (g.cells()[0] * g.cells()[1]);
    const Eigen::Vector3d y = g.lower() + Eigen::Vector3d((double(i) + 0.5) * g.spacing()[0],
                                                          (double(j) + 0.5) * g.spacing()[1],
                                                          (double(k) + 0.5) * g.spacing()[2]);
    const double dist = (y - x).norm();
    if (dist <= 3 * s) raw[c] = std::exp(-dist * dist / (2 * s * s));
  }
  if (raw.empty()) raw[cell_of(g, x)] = 1.0;
  return normalised(raw);
}

struct Reference {
  std::vector<MappingParams> params;  // parameter sets to test (each with the defaults)
  std::function<Row(const CouplingGrid&, const Eigen::Vector3d&, double, const MappingParams&)> row;
};

// One entry per registered method: the completeness test fails without it.
const std::map<std::string, Reference>& reference_table() {
  static const std::map<std::string, Reference> table = {
      {"pcm", {{{}}, ref_pcm}},
      // Even and odd k (odd: the centre point lies on the particle centre), the default 5.
      {"divided", {{{{"resolution", 2}}, {{"resolution", 5}}, {{"resolution", 6}}}, ref_divided}},
      // A kernel narrower than a cell (all in the home cell) and two that span several.
      {"gaussian", {{{{"sigma", 0.01}}, {{"sigma", 0.15}}, {{"sigma", 0.4}}}, ref_gaussian}},
  };
  return table;
}

// Particles in the box [0, 1] x [0, 2] x [0, 1.5] of 4 x 5 x 3 cells (not cubes): inside,
// on cell faces, on the box faces and corners, sticking out of the box.
struct Particles {
  std::vector<std::uint64_t> id;
  std::vector<double> pos, vel, dia;
  [[nodiscard]] ParticleView view() const { return {id, pos, vel, dia}; }
};

Particles particles() {
  Particles p;
  const std::vector<std::array<double, 4>> xd = {
      {0.31, 0.77, 0.41, 0.1},   {0.5, 0.8, 0.5, 0.3},  {0.25, 0.4, 0.5, 0.2},
      {0.0, 0.0, 0.0, 0.2},      {1.0, 2.0, 1.5, 0.35}, {0.99, 1.01, 0.02, 0.12},
      {0.62, 1.93, 1.1, 0.5},    {0.5, 1.0, 0.75, 0.6}, {0.125, 0.2, 0.25, 0.05},
      {0.874, 1.61, 1.37, 0.27},
  };
  for (std::size_t i = 0; i < xd.size(); ++i) {
    p.id.push_back(i);
    p.pos.insert(p.pos.end(), {xd[i][0], xd[i][1], xd[i][2]});
    p.vel.insert(p.vel.end(), {0, 0, 0});
    p.dia.push_back(xd[i][3]);
  }
  return p;
}

}  // namespace

// Every registered method matches its reference on every particle: the same cells, and
// weights to 1e-14 (the references add the same shares, in another order for gaussian's
// total and with floor instead of the library's truncating cell index: round-off only).
TEST(MappingRegistry, EveryMethodMatchesItsReference) {
  const CouplingGrid g({0, 0, 0}, {1, 2, 1.5}, {4, 5, 3});
  const Particles ps = particles();
  const auto p = ps.view();
  ASSERT_FALSE(builtin_mappings().entries().empty());
  for (const auto& method : builtin_mappings().entries()) {
    const auto it = reference_table().find(method.name);
    ASSERT_NE(it, reference_table().end())
        << "mapping '" << method.name << "' has no regression entry in reference_table()";
    for (const auto& params : it->second.params) {
      const auto o = wurster::coupler::mapping_options(method.name, params);
      const auto w = wurster::coupler::map_particles(g, p, o);
      ASSERT_EQ(w.offset.size(), p.size() + 1);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Eigen::Vector3d x(p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]);
        const Row want = it->second.row(g, x, p.diameter[i], o.params);
        Row got;
        for (std::size_t k = w.offset[i]; k < w.offset[i + 1]; ++k) got[w.cell[k]] = w.weight[k];
        ASSERT_EQ(got.size(), w.offset[i + 1] - w.offset[i]) << method.name << ": repeated cell";
        ASSERT_EQ(got.size(), want.size()) << method.name << " particle " << i;
        for (const auto& [cell, weight] : want) {
          ASSERT_EQ(got.count(cell), 1U) << method.name << " particle " << i << " cell " << cell;
          EXPECT_NEAR(got[cell], weight, 1e-14) << method.name << " particle " << i;
        }
      }
    }
  }
}

// A method flagged home_cell_only (filled in one pass without map_range) gives the rows its
// map_range gives.
TEST(MappingRegistry, HomeCellFastPathEqualsTheMethodsRows) {
  const CouplingGrid g({0, 0, 0}, {1, 2, 1.5}, {4, 5, 3});
  const Particles ps = particles();
  for (const auto& method : builtin_mappings().entries()) {
    if (!method.home_cell_only) continue;
    const auto o = wurster::coupler::mapping_options(method.name);
    const auto w = wurster::coupler::map_particles(g, ps.view(), o);
    wurster::coupler::MappingRows rows;
    ASSERT_EQ(method.map_range(g, ps.view(), o.params, 0, ps.id.size(), rows), ps.id.size());
    EXPECT_EQ(rows.length, std::vector<std::size_t>(ps.id.size(), 1));
    EXPECT_EQ(rows.cell, w.cell) << method.name;
    EXPECT_EQ(rows.weight, w.weight) << method.name;
  }
}

TEST(MappingRegistry, BadNamesAndParametersAreNamedWithWhatIsAllowed) {
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  using wurster::coupler::mapping_options;
  EXPECT_EQ(message([] { (void)mapping_options("nearest"); }),
            "unknown mapping 'nearest'; valid: " + builtin_mappings().names());
  EXPECT_EQ(message([] {
              (void)mapping_options("divided", {{"sigma", 1.0}});
            }),
            "mapping 'divided' has no parameter 'sigma'; valid parameters: resolution");
  EXPECT_EQ(message([] {
              (void)mapping_options("pcm", {{"sigma", 1.0}});
            }),
            "mapping 'pcm' has no parameter 'sigma'; valid parameters: (none)");
  EXPECT_EQ(message([] {
              (void)mapping_options("divided", {{"resolution", 21}});
            }),
            "mapping 'divided' parameter 'resolution' = 21 is outside its range [2, 20]");
  EXPECT_EQ(message([] {
              (void)mapping_options("divided", {{"resolution", 4.5}});
            }),
            "mapping 'divided' parameter 'resolution' = 4.5 must be an integer");
  EXPECT_EQ(message([] {
              (void)mapping_options("gaussian", {{"sigma", -1e-3}});
            }),
            "mapping 'gaussian' parameter 'sigma' = -0.001 is outside its range [0, inf] m");
  const auto o = mapping_options("gaussian");
  EXPECT_EQ(o.method->name, "gaussian");
  EXPECT_EQ(o.params.at("sigma"), 3.5e-3);  // the declared default
  EXPECT_EQ(wurster::coupler::MappingOptions{}.method->name, "pcm");
}

TEST(MappingRegistry, DuplicateOrIncompleteEntriesAreBugs) {
  wurster::coupler::MappingRegistry r;
  wurster::coupler::register_builtin_mappings(r);
  EXPECT_THROW(r.add(*builtin_mappings().find("pcm")), std::logic_error);
  wurster::coupler::MappingMethod none;
  none.name = "none";
  EXPECT_THROW(r.add(none), std::logic_error);
}

// The config schema offers exactly the registered methods, with their docs, and a key
// coupling.<method>.<parameter> per parameter with its default, unit, range and type, valid
// only with that method.
TEST(MappingRegistry, TheSchemaListsTheMethodsOfTheTable) {
  const auto schema = wurster::runconfig::build_run_schema();
  const auto* choice = schema.find("coupling.mapping");
  ASSERT_NE(choice, nullptr);
  std::vector<std::string> names;
  for (const auto& m : builtin_mappings().entries()) {
    names.push_back(m.name);
    EXPECT_NE(choice->doc.find(m.name + " = " + m.doc), std::string::npos) << choice->doc;
    for (const auto& p : m.params) {
      const auto* key = schema.find("coupling." + m.name + "." + p.name);
      ASSERT_NE(key, nullptr) << m.name << "." << p.name;
      EXPECT_EQ(key->type,
                p.integer ? wurster::config::KeyType::kInt : wurster::config::KeyType::kDouble);
      EXPECT_EQ(key->doc, p.doc);
      if (p.integer) {
        EXPECT_EQ(static_cast<double>(std::get<std::int64_t>(key->default_value)), p.default_value);
      } else {
        EXPECT_EQ(std::get<double>(key->default_value), p.default_value);
      }
      EXPECT_EQ(key->unit, p.unit);
      EXPECT_EQ(key->min, p.min);
      // No upper bound declared: the schema may add the physical one of the key's unit
      // (libs/runconfig/src/ranges.cpp), so only a declared bound is compared.
      if (!std::isinf(p.max)) {
        EXPECT_EQ(key->max, p.max);
      }
      ASSERT_TRUE(key->when.has_value());
      EXPECT_EQ(key->when->path, "coupling.mapping");
      EXPECT_EQ(key->when->equals, m.name);
    }
  }
  EXPECT_EQ(choice->choices, names);
}
