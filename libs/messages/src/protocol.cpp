#include "wurster/messages/protocol.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

namespace wurster::messages {

ProtocolError::ProtocolError(const std::string& field, const std::string& message)
    : std::runtime_error(field + ": " + message), field_(field) {}

namespace {

// Length of the valid UTF-8 sequence at s[i] (no overlong forms, no surrogates, at most
// U+10FFFF, no C1 control), or 0.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xbf;  // allowed range of the second byte
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2;
    lo = c == 0xc2 ? 0xa0 : 0x80;  // U+0080-U+009F are control characters (C1): escaped
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    lo = c == 0xe0 ? 0xa0 : 0x80;
    hi = c == 0xed ? 0x9f : 0xbf;
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    lo = c == 0xf0 ? 0x90 : 0x80;
    hi = c == 0xf4 ? 0x8f : 0xbf;
  } else {
    return 0;
  }
  if (i + n > s.size() || b(1) < lo || b(1) > hi) {
    return 0;
  }
  for (std::size_t k = 2; k < n; ++k) {
    if (b(k) < 0x80 || b(k) > 0xbf) {
      return 0;
    }
  }
  return n;
}

}  // namespace

std::string printable(std::string_view text, std::size_t max) {
  static const char* hex = "0123456789abcdef";
  const std::string_view kept = text.substr(0, max);
  std::string out;
  out.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size();) {
    const auto c = static_cast<unsigned char>(kept[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
      ++i;
    } else if (c == '\n') {
      out += "\\n";
      ++i;
    } else if (c == '\t') {
      out += "\\t";
      ++i;
    } else if (c == '\\') {
      out += "\\\\";
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8_length(kept, i) : 0; n > 0) {
      out.append(kept.substr(i, n));
      i += n;
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
      ++i;
    }
  }
  if (text.size() > max) {
    out += "...(" + std::to_string(text.size()) + " bytes)";
  }
  return out;
}

std::string role_name(v1::Role role) {
  switch (role) {
    case v1::ROLE_COUPLER:
      return "coupler";
    case v1::ROLE_DEM:
      return "dem-node";
    case v1::ROLE_CFD:
      return "cfd-node";
    case v1::ROLE_DRYING:
      return "drying-node";
    default:
      return "unknown-role(" + std::to_string(static_cast<int>(role)) + ")";
  }
}

std::string payload_name(const v1::Envelope& env) {
  if (env.payload_case() == v1::Envelope::PAYLOAD_NOT_SET) {
    return "none";
  }
  const auto* field = v1::Envelope::descriptor()->FindFieldByNumber(env.payload_case());
  return field != nullptr ? field->name() : "unknown";
}

void check_version(const v1::Envelope& env) {
  if (env.protocol_version() != kProtocolVersion) {
    std::ostringstream os;
    os << "protocol version mismatch: "
       << (env.sender_name().empty() ? "peer" : printable(env.sender_name()))
       << " speaks wurster.v1 protocol version " << env.protocol_version()
       << ", this build speaks version " << kProtocolVersion
       << "; rebuild both sides from the same release";
    throw ProtocolError("envelope.protocol_version", os.str());
  }
}

namespace {

void check_count(std::uint64_t count, const std::string& path) {
  if (count > kMaxCount) {
    throw ProtocolError(path, "declared count " + std::to_string(count) + " exceeds the limit " +
                                  std::to_string(kMaxCount));
  }
}

// A repeated field must hold exactly per_item * count values.
template <typename Repeated>
void check_len(const Repeated& field, std::uint64_t count, std::uint64_t per_item,
               const std::string& path, const char* count_name) {
  const auto have = static_cast<std::uint64_t>(field.size());
  const std::uint64_t want = per_item * count;
  if (have != want) {
    std::ostringstream os;
    os << "has " << have << " values, expected " << want << " (" << (per_item == 1 ? "" : "3 x ")
       << count_name << " = " << (per_item == 1 ? "" : "3 x ") << count << ")"
       << (have < want ? ": array truncated" : ": array oversized");
    throw ProtocolError(path, os.str());
  }
}

// Optional arrays may be empty (absent) or complete.
template <typename Repeated>
void check_len_optional(const Repeated& field, std::uint64_t count, std::uint64_t per_item,
                        const std::string& path, const char* count_name) {
  if (field.size() != 0) {
    check_len(field, count, per_item, path, count_name);
  }
}

// An array that a flag of its message says was left out must be empty.
template <typename Repeated>
void check_left_out(const Repeated& field, const std::string& path, const char* flag) {
  if (field.size() != 0) {
    throw ProtocolError(path, std::string("must be empty when ") + flag + " is set");
  }
}

template <typename Repeated>
void check_finite(const Repeated& field, const std::string& path,
                  std::span<const double* const> finite) {
  const double* v = field.data();
  const auto n = static_cast<std::size_t>(field.size());
  if (n == 0 || std::find(finite.begin(), finite.end(), v) != finite.end() || all_finite(v, n)) {
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      throw ProtocolError(path, "value " + std::to_string(i) + " is not finite");
    }
  }
}

// A particle property that must be a finite positive number (diameter, density): one
// compare per value, a NaN fails it too; the message names the particle and the value.
template <typename Repeated>
void check_positive(const Repeated& field, const std::string& path, const char* what,
                    const char* unit) {
  const double* v = field.data();
  const int n = field.size();
  for (int i = 0; i < n; ++i) {
    if (!(v[i] > 0.0 && v[i] <= std::numeric_limits<double>::max())) {
      std::ostringstream os;
      os << "particle " << i << " has " << what << " " << v[i] << " " << unit
         << " (must be finite and > 0)";
      throw ProtocolError(path, os.str());
    }
  }
}

}  // namespace

void validate(const v1::ParticleState& m, const std::string& path,
              std::span<const double* const> finite) {
  check_count(m.count(), path + ".count");
  if (m.properties_unchanged()) {
    // The receiver fills them in from the previous state (the coupler's complete_state).
    check_left_out(m.id(), path + ".id", "properties_unchanged");
    check_left_out(m.diameter(), path + ".diameter", "properties_unchanged");
    check_left_out(m.density(), path + ".density", "properties_unchanged");
  } else {
    check_len(m.id(), m.count(), 1, path + ".id", "count");
    check_len(m.diameter(), m.count(), 1, path + ".diameter", "count");
    check_len(m.density(), m.count(), 1, path + ".density", "count");
  }
  check_len(m.position(), m.count(), 3, path + ".position", "count");
  check_len(m.velocity(), m.count(), 3, path + ".velocity", "count");
  check_len_optional(m.angular_velocity(), m.count(), 3, path + ".angular_velocity", "count");
  check_finite(m.position(), path + ".position", finite);
  check_finite(m.velocity(), path + ".velocity", finite);
  check_positive(m.diameter(), path + ".diameter", "diameter", "m");
  check_positive(m.density(), path + ".density", "density", "kg/m3");
}

void validate(const v1::GridDescriptor& m, const std::string& path) {
  if (m.lower_size() != 3) {
    throw ProtocolError(path + ".lower",
                        "has " + std::to_string(m.lower_size()) + " values, expected 3");
  }
  if (m.upper_size() != 3) {
    throw ProtocolError(path + ".upper",
                        "has " + std::to_string(m.upper_size()) + " values, expected 3");
  }
  if (m.cells_size() != 3) {
    throw ProtocolError(path + ".cells",
                        "has " + std::to_string(m.cells_size()) + " values, expected 3");
  }
  std::uint64_t n = 1;
  for (int d = 0; d < 3; ++d) {
    if (!(m.upper(d) > m.lower(d))) {
      throw ProtocolError(path + ".upper", "upper must exceed lower in every direction");
    }
    if (m.cells(d) < 1) {
      throw ProtocolError(path + ".cells", "every direction needs at least one cell");
    }
    n *= m.cells(d);
  }
  check_count(n, path + ".cells");
}

std::uint64_t cell_count(const v1::GridDescriptor& grid) {
  return static_cast<std::uint64_t>(grid.cells(0)) * grid.cells(1) * grid.cells(2);
}

std::uint64_t cell_count(const v1::GridDescriptor& grid, const v1::PlaneRange& planes) {
  return static_cast<std::uint64_t>(grid.cells(0)) * grid.cells(1) * planes.count();
}

std::vector<CellArray> cell_arrays(google::protobuf::Message& m) {
  namespace gp = google::protobuf;
  std::vector<CellArray> out;
  const gp::Descriptor* d = m.GetDescriptor();
  const gp::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const gp::FieldDescriptor* f = d->field(i);
    if (f->is_repeated() && f->cpp_type() == gp::FieldDescriptor::CPPTYPE_DOUBLE) {
      // The aggregate accessor is deprecated in favour of RepeatedFieldRef, which has no
      // contiguous data(); the arrays are copied in blocks (still supported in 3.21; the
      // transport's frames.cpp does the same).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
      out.push_back({f->name(), r->MutableRepeatedField<double>(&m, f)});
#pragma GCC diagnostic pop
    }
  }
  return out;
}

namespace {

// The cells a message with `has_planes` covers: its planes' (checked to lie in the grid) or
// the whole grid's. `first`: the whole-grid index of its first cell.
std::uint64_t covered_cells(const v1::GridDescriptor& grid, bool has_planes,
                            const v1::PlaneRange& planes, const std::string& path,
                            std::uint64_t* first = nullptr) {
  if (!has_planes) {
    if (first != nullptr) *first = 0;
    return cell_count(grid);
  }
  const std::uint64_t nz = grid.cells(2);
  if (planes.count() < 1 || std::uint64_t{planes.first()} + planes.count() > nz) {
    throw ProtocolError(path + ".planes", "z-planes [" + std::to_string(planes.first()) + ", " +
                                              std::to_string(planes.first() + planes.count()) +
                                              "): must be at least one plane of the grid's " +
                                              std::to_string(nz));
  }
  if (first != nullptr) {
    *first = static_cast<std::uint64_t>(grid.cells(0)) * grid.cells(1) * planes.first();
  }
  return cell_count(grid, planes);
}

}  // namespace

void validate(const v1::GasFields& m, const std::string& path,
              std::span<const double* const> finite) {
  validate(m.grid(), path + ".grid");
  std::uint64_t own = 0;  // the first cell of its planes
  const std::uint64_t n = covered_cells(m.grid(), m.has_planes(), m.planes(), path, &own);
  check_len(m.velocity(), n, 3, path + ".velocity", "cells");
  check_len(m.pressure_gradient(), n, 3, path + ".pressure_gradient", "cells");
  check_len(m.temperature(), n, 1, path + ".temperature", "cells");
  check_len(m.vapour_fraction(), n, 1, path + ".vapour_fraction", "cells");
  check_len_optional(m.exchange_temperature(), n, 1, path + ".exchange_temperature", "cells");
  check_len_optional(m.exchange_vapour_fraction(), n, 1, path + ".exchange_vapour_fraction",
                     "cells");
  check_finite(m.velocity(), path + ".velocity", finite);
  for (int i = 0; i < m.solid_cell_size(); ++i) {
    const std::uint32_t c = m.solid_cell(i);
    if (c < own || c >= own + n || (i > 0 && c <= m.solid_cell(i - 1))) {
      throw ProtocolError(path + ".solid_cell[" + std::to_string(i) + "]",
                          "cell " + std::to_string(c) + ": must be one of the cells [" +
                              std::to_string(own) + ", " + std::to_string(own + n) +
                              ") it covers, ascending");
    }
  }
  for (int i = 0; i < m.wall_face_size(); ++i) {
    const std::uint32_t f = m.wall_face(i);
    const std::uint64_t c = f / 3;
    const int d = static_cast<int>(f % 3);
    const std::uint64_t nx = m.grid().cells(0), ny = m.grid().cells(1);
    const std::uint64_t along = d == 0 ? c % nx : d == 1 ? (c / nx) % ny : c / (nx * ny);
    if (c < own || c >= own + n || along + 1 >= m.grid().cells(d) ||
        (i > 0 && f <= m.wall_face(i - 1))) {
      throw ProtocolError(path + ".wall_face[" + std::to_string(i) + "]",
                          "face " + std::to_string(f) + " (cell " + std::to_string(c) + ", axis " +
                              std::to_string(d) +
                              "): must be 3 c + d of a cell c it covers with a neighbour "
                              "along d inside the grid, ascending");
    }
  }
  if (!(m.density() > 0.0)) {
    throw ProtocolError(path + ".density", "must be > 0");
  }
  if (!(m.viscosity() > 0.0)) {
    throw ProtocolError(path + ".viscosity", "must be > 0");
  }
}

void validate(const v1::DemAdvance& m, const std::string& path,
              std::span<const double* const> finite) {
  if (!(m.dt_dem() > 0.0)) {
    throw ProtocolError(path + ".dt_dem", "must be > 0");
  }
  if (m.substeps() < 1) {
    throw ProtocolError(path + ".substeps", "must be >= 1");
  }
  check_count(m.count(), path + ".count");
  if (m.ids_as_last_state()) {
    check_left_out(m.id(), path + ".id", "ids_as_last_state");
  } else {
    check_len(m.id(), m.count(), 1, path + ".id", "count");
  }
  check_len(m.force(), m.count(), 3, path + ".force", "count");
  check_len_optional(m.force_end(), m.count(), 3, path + ".force_end", "count");
  check_finite(m.force(), path + ".force", finite);
}

void validate(const v1::CfdAdvance& m, const std::string& path) {
  if (!(m.dt() > 0.0)) {
    throw ProtocolError(path + ".dt", "must be > 0");
  }
  validate(m.grid(), path + ".grid");
  const std::uint64_t n = covered_cells(m.grid(), m.has_planes(), m.planes(), path);
  check_len(m.gas_fraction(), n, 1, path + ".gas_fraction", "cells");
  check_len(m.drag_implicit(), n, 1, path + ".drag_implicit", "cells");
  check_len(m.drag_explicit(), n, 3, path + ".drag_explicit", "cells");
  check_len_optional(m.heat_source(), n, 1, path + ".heat_source", "cells");
  check_len_optional(m.vapour_source(), n, 1, path + ".vapour_source", "cells");
  check_len_optional(m.heat_implicit(), n, 1, path + ".heat_implicit", "cells");
  check_len_optional(m.heat_explicit(), n, 1, path + ".heat_explicit", "cells");
  check_len_optional(m.vapour_implicit(), n, 1, path + ".vapour_implicit", "cells");
  check_len_optional(m.vapour_explicit(), n, 1, path + ".vapour_explicit", "cells");
  check_len_optional(m.vapour_enthalpy_implicit(), n, 1, path + ".vapour_enthalpy_implicit",
                     "cells");
  check_len_optional(m.vapour_enthalpy_explicit(), n, 1, path + ".vapour_enthalpy_explicit",
                     "cells");
}

void validate(const v1::DryingAdvance& m, const std::string& path) {
  if (!(m.dt() > 0.0)) {
    throw ProtocolError(path + ".dt", "must be > 0");
  }
  check_count(m.count(), path + ".count");
  const auto n = static_cast<std::uint64_t>(m.count());
  check_len(m.id(), n, 1, path + ".id", "count");
  check_len(m.diameter(), n, 1, path + ".diameter", "count");
  check_len(m.gas_temperature(), n, 1, path + ".gas_temperature", "count");
  check_len(m.vapour_fraction(), n, 1, path + ".vapour_fraction", "count");
  check_len(m.gas_fraction(), n, 1, path + ".gas_fraction", "count");
  check_len(m.reynolds(), n, 1, path + ".reynolds", "count");
  check_len(m.spray_flux(), n, 1, path + ".spray_flux", "count");
  check_len(m.density(), n, 1, path + ".density", "count");
  check_len_optional(m.position(), n, 3, path + ".position", "count");
  check_len_optional(m.heat_exchanged(), n, 1, path + ".heat_exchanged", "count");
  check_len_optional(m.vapour_exchanged(), n, 1, path + ".vapour_exchanged", "count");
}

void validate(const v1::DryingState& m, const std::string& path) {
  check_count(m.count(), path + ".count");
  const auto n = static_cast<std::uint64_t>(m.count());
  check_len(m.id(), n, 1, path + ".id", "count");
  check_len(m.temperature(), n, 1, path + ".temperature", "count");
  check_len(m.liquid_mass(), n, 1, path + ".liquid_mass", "count");
  check_len(m.coating_mass(), n, 1, path + ".coating_mass", "count");
  check_len(m.heat_to_gas(), n, 1, path + ".heat_to_gas", "count");
  check_len(m.vapour_to_gas(), n, 1, path + ".vapour_to_gas", "count");
  check_len_optional(m.vapour_enthalpy_to_gas(), n, 1, path + ".vapour_enthalpy_to_gas", "count");
  check_len_optional(m.film_thickness(), n, 1, path + ".film_thickness", "count");
  check_len_optional(m.spray_received(), n, 1, path + ".spray_received", "count");
  check_len_optional(m.heat_conductance(), n, 1, path + ".heat_conductance", "count");
  check_len_optional(m.surface_temperature(), n, 1, path + ".surface_temperature", "count");
  check_len_optional(m.mass_conductance(), n, 1, path + ".mass_conductance", "count");
  check_len_optional(m.surface_vapour_fraction(), n, 1, path + ".surface_vapour_fraction", "count");
  check_len_optional(m.vapour_enthalpy(), n, 1, path + ".vapour_enthalpy", "count");
}

bool all_finite(const double* values, std::size_t n) {
  // A double is NaN or infinite iff its 11 exponent bits are all set; adding one unit of
  // the exponent to the masked bits then carries into the sign bit. Four accumulators of
  // two lanes (SSE2 has no 64-bit compare), OR-ed at the end: no branch per value.
  using Lanes = std::uint64_t __attribute__((vector_size(16)));
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL;
  constexpr std::uint64_t kUnit = 0x0010000000000000ULL;
  Lanes a0 = {0, 0}, a1 = a0, a2 = a0, a3 = a0;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    Lanes b0, b1, b2, b3;
    std::memcpy(&b0, values + i, sizeof b0);
    std::memcpy(&b1, values + i + 2, sizeof b1);
    std::memcpy(&b2, values + i + 4, sizeof b2);
    std::memcpy(&b3, values + i + 6, sizeof b3);
    a0 |= (b0 & kExponent) + kUnit;
    a1 |= (b1 & kExponent) + kUnit;
    a2 |= (b2 & kExponent) + kUnit;
    a3 |= (b3 & kExponent) + kUnit;
  }
  const Lanes a = a0 | a1 | a2 | a3;
  std::uint64_t acc = a[0] | a[1];
  for (; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, values + i, sizeof bits);
    acc |= (bits & kExponent) + kUnit;
  }
  return (acc >> 63) == 0;
}

void validate(const v1::Envelope& env, std::span<const double* const> finite) {
  check_version(env);
  if (env.sender_role() == v1::ROLE_UNSPECIFIED) {
    throw ProtocolError("envelope.sender_role", "is ROLE_UNSPECIFIED");
  }
  switch (env.payload_case()) {
    case v1::Envelope::kReady:
      if (env.ready().has_particles()) {
        validate(env.ready().particles(), "ready.particles", finite);
      } else if (env.ready().has_gas()) {
        validate(env.ready().gas(), "ready.gas", finite);
      } else if (env.ready().has_drying()) {
        validate(env.ready().drying(), "ready.drying");
      }
      break;
    case v1::Envelope::kDemAdvance:
      validate(env.dem_advance(), "dem_advance", finite);
      break;
    case v1::Envelope::kParticleState:
      validate(env.particle_state(), "particle_state", finite);
      break;
    case v1::Envelope::kCfdAdvance:
      validate(env.cfd_advance());
      break;
    case v1::Envelope::kGasFields:
      validate(env.gas_fields(), "gas_fields", finite);
      break;
    case v1::Envelope::kDryingAdvance:
      validate(env.drying_advance());
      break;
    case v1::Envelope::kDryingState:
      validate(env.drying_state());
      break;
    case v1::Envelope::PAYLOAD_NOT_SET:
      throw ProtocolError("envelope.payload", "no payload set");
    default:
      break;
  }
}

}  // namespace wurster::messages
