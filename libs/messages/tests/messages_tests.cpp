// Protocol validation: versions and array lengths are checked and refusals name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "wurster/messages/protocol.hpp"

namespace wm = wurster::messages;
namespace v1 = wurster::v1;

namespace {

v1::ParticleState make_state(std::uint32_t n) {
  v1::ParticleState s;
  s.set_count(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    s.add_id(i);
    s.add_diameter(1e-3);
    s.add_density(1500);
    for (int d = 0; d < 3; ++d) {
      s.add_position(0.0);
      s.add_velocity(0.0);
    }
  }
  return s;
}

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const wm::ProtocolError& e) {
    return e.field() + " | " + e.what();
  }
  return "no error";
}

}  // namespace

TEST(Protocol, ValidStatePasses) { EXPECT_NO_THROW(wm::validate(make_state(5))); }

TEST(Protocol, TruncatedPositionIsRefusedNamingField) {
  auto s = make_state(4);
  s.mutable_position()->RemoveLast();
  const auto msg = field_of([&] { wm::validate(s); });
  EXPECT_NE(msg.find("particle_state.position |"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has 11 values, expected 12"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(Protocol, OversizedIdIsRefusedNamingField) {
  auto s = make_state(4);
  s.add_id(99);
  const auto msg = field_of([&] { wm::validate(s); });
  EXPECT_NE(msg.find("particle_state.id |"), std::string::npos) << msg;
  EXPECT_NE(msg.find("oversized"), std::string::npos) << msg;
}

TEST(Protocol, AbsurdCountIsRefused) {
  v1::ParticleState s;
  s.set_count(4'000'000'000U);
  const auto msg = field_of([&] { wm::validate(s); });
  EXPECT_NE(msg.find("particle_state.count"), std::string::npos) << msg;
}

TEST(Protocol, DemAdvanceForceLength) {
  v1::DemAdvance a;
  a.set_dt_dem(1e-5);
  a.set_substeps(10);
  a.set_count(2);
  a.add_id(0);
  a.add_id(1);
  for (int i = 0; i < 5; ++i) {
    a.add_force(0.0);
  }
  EXPECT_NE(field_of([&] { wm::validate(a); }).find("dem_advance.force |"), std::string::npos);
  a.add_force(0.0);
  EXPECT_NO_THROW(wm::validate(a));
}

// Protocol version 2: a state whose id, diameter and density are unchanged leaves them out,
// and forces in the order of the last state leave out their ids; the flag and the arrays
// must agree.
TEST(Protocol, PropertiesUnchangedStateLeavesThemOut) {
  auto s = make_state(3);
  s.clear_id();
  s.clear_diameter();
  s.clear_density();
  EXPECT_NE(field_of([&] { wm::validate(s); }).find("particle_state.id |"), std::string::npos);
  s.set_properties_unchanged(true);
  EXPECT_NO_THROW(wm::validate(s));
  s.add_diameter(1e-3);
  const auto msg = field_of([&] { wm::validate(s); });
  EXPECT_NE(msg.find("particle_state.diameter | "), std::string::npos) << msg;
  EXPECT_NE(msg.find("must be empty when properties_unchanged is set"), std::string::npos) << msg;
  s.mutable_position()->RemoveLast();  // positions are always checked
  s.clear_diameter();
  EXPECT_NE(field_of([&] { wm::validate(s); }).find("particle_state.position |"),
            std::string::npos);
}

TEST(Protocol, DemAdvanceIdsAsLastState) {
  v1::DemAdvance a;
  a.set_dt_dem(1e-5);
  a.set_substeps(10);
  a.set_count(2);
  for (int i = 0; i < 6; ++i) {
    a.add_force(0.0);
  }
  EXPECT_NE(field_of([&] { wm::validate(a); }).find("dem_advance.id |"), std::string::npos);
  a.set_ids_as_last_state(true);
  EXPECT_NO_THROW(wm::validate(a));
  a.add_id(0);
  EXPECT_NE(field_of([&] { wm::validate(a); }).find("must be empty when ids_as_last_state"),
            std::string::npos);
}

TEST(Protocol, GasFieldsChecksAgainstGridCells) {
  v1::GasFields g;
  auto* grid = g.mutable_grid();
  for (int d = 0; d < 3; ++d) {
    grid->add_lower(0.0);
    grid->add_upper(1.0);
    grid->add_cells(2);
  }
  g.set_density(1.2);
  g.set_viscosity(1.8e-5);
  for (int i = 0; i < 8; ++i) {
    g.add_temperature(293);
    g.add_vapour_fraction(0);
    for (int d = 0; d < 3; ++d) {
      g.add_velocity(0);
      g.add_pressure_gradient(0);
    }
  }
  EXPECT_NO_THROW(wm::validate(g));
  g.add_temperature(1);
  EXPECT_NE(field_of([&] { wm::validate(g); }).find("gas_fields.temperature |"), std::string::npos);
}

// Ready's wall faces (GasFields.wall_face, 3 c + d): a face needs a neighbour cell along d
// inside the grid, and the list is ascending; the refusal names the entry.
TEST(Protocol, WallFaceOutsideTheGridIsRefusedNamingTheEntry) {
  v1::GasFields g;
  auto* grid = g.mutable_grid();
  for (int d = 0; d < 3; ++d) {
    grid->add_lower(0.0);
    grid->add_upper(1.0);
    grid->add_cells(2);
  }
  g.set_density(1.2);
  g.set_viscosity(1.8e-5);
  for (int i = 0; i < 8; ++i) {
    g.add_temperature(293);
    g.add_vapour_fraction(0);
    for (int d = 0; d < 3; ++d) {
      g.add_velocity(0);
      g.add_pressure_gradient(0);
    }
  }
  g.add_wall_face(3 * 0 + 0);  // cell 0 | cell 1
  g.add_wall_face(3 * 0 + 2);  // cell 0 | cell 4
  EXPECT_NO_THROW(wm::validate(g));
  g.add_wall_face(3 * 1 + 0);  // cell 1 is the last along x: no neighbour
  EXPECT_NE(
      field_of([&] { wm::validate(g); }).find("gas_fields.wall_face[2]: face 3 (cell 1, axis 0)"),
      std::string::npos)
      << field_of([&] { wm::validate(g); });
  g.mutable_wall_face()->RemoveLast();
  g.add_wall_face(1);  // not ascending
  EXPECT_NE(field_of([&] { wm::validate(g); }).find("gas_fields.wall_face[2] |"),
            std::string::npos);
}

// A gas rank's message (GasFields.planes, CfdAdvance.planes): its arrays hold the cells of
// its whole z-planes, its solid cells and wall faces are its own (whole-grid indices), and
// the planes lie in the grid.
TEST(Protocol, PlanesOfAGasRankSetTheCellsItsArraysHold) {
  v1::GasFields g;
  auto* grid = g.mutable_grid();
  for (int d = 0; d < 3; ++d) {
    grid->add_lower(0.0);
    grid->add_upper(1.0);
    grid->add_cells(d < 2 ? 2 : 3);  // 4 cells a plane, 3 planes
  }
  g.set_density(1.2);
  g.set_viscosity(1.8e-5);
  g.mutable_planes()->set_first(1);
  g.mutable_planes()->set_count(2);  // cells 4-11
  for (int i = 0; i < 8; ++i) {
    g.add_temperature(293);
    g.add_vapour_fraction(0);
    for (int d = 0; d < 3; ++d) {
      g.add_velocity(0);
      g.add_pressure_gradient(0);
    }
  }
  g.add_solid_cell(5);
  g.add_wall_face(3 * 4 + 2);  // cell 4 | cell 8, both its own
  EXPECT_NO_THROW(wm::validate(g));
  g.add_solid_cell(2);  // below its planes (and not ascending)
  EXPECT_NE(field_of([&] { wm::validate(g); })
                .find("gas_fields.solid_cell[1]: cell 2: must be "
                      "one of the cells [4, 12)"),
            std::string::npos)
      << field_of([&] { wm::validate(g); });
  g.mutable_solid_cell()->RemoveLast();
  g.add_wall_face(3 * 8 + 2);  // cell 8 is on the top plane: no neighbour along z
  EXPECT_NE(field_of([&] { wm::validate(g); }).find("gas_fields.wall_face[1]"), std::string::npos);
  g.mutable_wall_face()->RemoveLast();
  g.mutable_planes()->set_count(3);  // planes 1-3 of 3
  EXPECT_NE(field_of([&] { wm::validate(g); })
                .find("gas_fields.planes: z-planes [1, 4): must be at least one plane of the "
                      "grid's 3"),
            std::string::npos)
      << field_of([&] { wm::validate(g); });
  g.mutable_planes()->set_count(1);  // 4 cells, arrays of 8
  EXPECT_NE(field_of([&] { wm::validate(g); }).find("gas_fields.velocity |"), std::string::npos);

  v1::CfdAdvance a;
  a.set_dt(1e-3);
  *a.mutable_grid() = *grid;
  a.mutable_planes()->set_first(2);
  a.mutable_planes()->set_count(1);
  a.mutable_gas_fraction()->Resize(4, 1.0);
  a.mutable_drag_implicit()->Resize(4, 0.0);
  a.mutable_drag_explicit()->Resize(12, 0.0);
  EXPECT_NO_THROW(wm::validate(a));
  a.mutable_planes()->set_count(0);
  EXPECT_NE(field_of([&] { wm::validate(a); }).find("cfd_advance.planes |"), std::string::npos);
  a.clear_planes();  // the whole grid: 12 cells
  EXPECT_NE(field_of([&] { wm::validate(a); }).find("cfd_advance.gas_fraction |"),
            std::string::npos);
}

// The per-cell arrays both sides deal out and put together: every repeated double field.
TEST(Protocol, CellArraysAreTheRepeatedDoubleFields) {
  v1::CfdAdvance a;
  std::vector<std::string> names;
  for (const auto& c : wm::cell_arrays(a)) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{
                       "gas_fraction", "drag_implicit", "drag_explicit", "heat_source",
                       "vapour_source", "heat_implicit", "heat_explicit", "vapour_implicit",
                       "vapour_explicit", "vapour_enthalpy_implicit", "vapour_enthalpy_explicit"}));
  v1::GasFields g;
  names.clear();
  for (const auto& c : wm::cell_arrays(g)) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"velocity", "pressure_gradient", "temperature",
                                             "vapour_fraction", "exchange_temperature",
                                             "exchange_vapour_fraction"}));
  wm::cell_arrays(g)[2].values->Add(300.0);
  EXPECT_EQ(g.temperature_size(), 1);  // the message's own field
}

TEST(Protocol, BadGridIsRefused) {
  v1::GridDescriptor grid;
  grid.add_lower(0);
  grid.add_lower(0);
  EXPECT_NE(field_of([&] { wm::validate(grid); }).find("grid.lower"), std::string::npos);
}

TEST(Protocol, VersionMismatchNamesBothVersions) {
  v1::Envelope env;
  env.set_protocol_version(wm::kProtocolVersion + 6);
  env.set_sender_name("dem-node");
  const auto msg = field_of([&] { wm::check_version(env); });
  EXPECT_NE(msg.find("version " + std::to_string(wm::kProtocolVersion + 6)), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("this build speaks version " + std::to_string(wm::kProtocolVersion)),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("dem-node"), std::string::npos) << msg;
}

TEST(Protocol, EnvelopeDispatchesToPayload) {
  v1::Envelope env;
  env.set_protocol_version(wm::kProtocolVersion);
  env.set_sender_role(v1::ROLE_DEM);
  *env.mutable_particle_state() = make_state(3);
  EXPECT_NO_THROW(wm::validate(env));
  env.mutable_particle_state()->mutable_velocity()->RemoveLast();
  EXPECT_NE(field_of([&] { wm::validate(env); }).find("particle_state.velocity"),
            std::string::npos);
  EXPECT_EQ(wm::payload_name(env), "particle_state");
}

TEST(Protocol, RoleNames) {
  EXPECT_EQ(wm::role_name(v1::ROLE_DEM), "dem-node");
  EXPECT_EQ(wm::role_name(v1::ROLE_CFD), "cfd-node");
  EXPECT_EQ(wm::role_name(v1::ROLE_DRYING), "drying-node");
  EXPECT_EQ(wm::role_name(v1::ROLE_COUPLER), "coupler");
}

// A value that is not finite is refused naming the array and its index, wherever it lies:
// in the first block of the scan, a later one, or the last value of a short final block;
// the largest finite double passes.
TEST(Protocol, ValueThatIsNotFiniteIsRefusedNamingFieldAndIndex) {
  const std::uint32_t n = 700;  // 2100 values: blocks of 512 and a short last one
  const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (const int at : {0, 511, 512, 1500, 3 * 700 - 1}) {
    for (const double value : bad) {
      auto s = make_state(n);
      s.set_position(at, value);
      const auto msg = field_of([&] { wm::validate(s); });
      EXPECT_NE(msg.find("particle_state.position | particle_state.position: value " +
                         std::to_string(at) + " is not finite"),
                std::string::npos)
          << msg;
      auto v = make_state(n);
      v.set_velocity(at, value);
      EXPECT_NE(field_of([&] {
                  wm::validate(v);
                }).find("velocity: value " + std::to_string(at) + " is not finite"),
                std::string::npos);
    }
  }
  auto s = make_state(n);
  s.set_position(5, std::numeric_limits<double>::max());
  s.set_velocity(7, -std::numeric_limits<double>::max());
  s.set_velocity(8, std::numeric_limits<double>::denorm_min());
  EXPECT_NO_THROW(wm::validate(s));
  v1::DemAdvance a;
  a.set_dt_dem(1e-5);
  a.set_substeps(10);
  a.set_count(n);
  for (std::uint32_t i = 0; i < n; ++i) a.add_id(i);
  for (std::uint32_t i = 0; i < 3 * n; ++i) a.add_force(1.0);
  a.set_force(1000, std::nan(""));
  EXPECT_NE(field_of([&] { wm::validate(a); }).find("force: value 1000 is not finite"),
            std::string::npos);
}

// A NaN density passed the coupler and was blamed on drying-node, the first to divide by it.
TEST(Protocol, ParticlePropertiesMustBeFiniteAndPositive) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const double bad : {std::nan(""), inf, -inf, 0.0, -1500.0}) {
    auto s = make_state(8);
    s.set_density(6, bad);
    std::string msg = field_of([&] { wm::validate(s); });
    EXPECT_NE(msg.find("particle_state.density | particle_state.density: particle 6 has density "),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("kg/m3 (must be finite and > 0)"), std::string::npos) << msg;
    auto d = make_state(8);
    d.set_diameter(3, bad);
    msg = field_of([&] { wm::validate(d); });
    EXPECT_NE(msg.find("particle_state.diameter | particle_state.diameter: particle 3 has "
                       "diameter "),
              std::string::npos)
        << msg;
    // In the dem-node's Ready too.
    v1::Envelope env;
    env.set_protocol_version(wm::kProtocolVersion);
    env.set_sender_role(v1::ROLE_DEM);
    *env.mutable_ready()->mutable_particles() = s;
    EXPECT_NE(field_of([&] { wm::validate(env); }).find("ready.particles.density"),
              std::string::npos);
  }
  auto s = make_state(4);
  s.set_density(0, std::numeric_limits<double>::max());
  s.set_diameter(1, std::numeric_limits<double>::denorm_min());
  EXPECT_NO_THROW(wm::validate(s));
}

TEST(Printable, PeerTextCannotStartALogLineOrCarryControlBytes) {
  // An Error text with a newline forged a run.log line before it was escaped.
  EXPECT_EQ(wm::printable("oops\n[wurster] run finished"), "oops\\n[wurster] run finished");
  EXPECT_EQ(wm::printable("a\rb\tc\x1b[2Jd\\"), "a\\x0db\\tc\\x1b[2Jd\\\\");
  EXPECT_EQ(wm::printable(std::string("nul\0x", 5)), "nul\\x00x");
  // Valid UTF-8 stays (degree sign, a CJK character, an emoji); broken UTF-8, overlong
  // forms, surrogates and C1 controls are escaped byte by byte.
  EXPECT_EQ(wm::printable("40 \xc2\xb0"
                          "C \xe6\xb0\x94 \xf0\x9f\x98\x80"),
            "40 \xc2\xb0"
            "C \xe6\xb0\x94 \xf0\x9f\x98\x80");
  EXPECT_EQ(wm::printable("\xff\xfe"), "\\xff\\xfe");
  EXPECT_EQ(wm::printable("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(wm::printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(wm::printable("\xc2\x9b"), "\\xc2\\x9b");           // C1 CSI
  EXPECT_EQ(wm::printable("\xe6\xb0"), "\\xe6\\xb0");           // cut short
  // Long text is cut, with its length.
  EXPECT_EQ(wm::printable(std::string(1000, 'a'), 10), "aaaaaaaaaa...(1000 bytes)");
}

TEST(Printable, VersionRefusalEscapesTheSendersName) {
  v1::Envelope env;
  env.set_protocol_version(wm::kProtocolVersion + 7);
  env.set_sender_name("x\n[coupler] forged");
  try {
    wm::check_version(env);
    FAIL() << "accepted";
  } catch (const wm::ProtocolError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x\\n[coupler] forged"), std::string::npos);
  }
}
