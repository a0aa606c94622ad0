#pragma once
// Protocol-level helpers around the generated wurster.v1 messages: the version, names,
// and validation of every payload's array lengths against its declared counts.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "wurster/v1/wurster.pb.h"

namespace wurster::messages {

/// Version of the wire protocol this build speaks (Envelope.protocol_version).
inline constexpr std::uint32_t kProtocolVersion = 2;  // 2: properties_unchanged, ids_as_last_state

/// Largest per-message array count accepted (particles or cells); guards against a
/// corrupt count making the receiver reserve absurd memory.
inline constexpr std::uint64_t kMaxCount = 100'000'000;

/// A message that breaks the protocol; field() names the offending field path.
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(const std::string& field, const std::string& message);
  /// Offending field path, e.g. "particle_state.position".
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Lower-case process name of a role: "coupler", "dem-node", "cfd-node", "drying-node".
[[nodiscard]] std::string role_name(v1::Role role);

/// Name of the payload case of an envelope, e.g. "particle_state", or "none".
[[nodiscard]] std::string payload_name(const v1::Envelope& env);

/// Throws ProtocolError if the envelope's protocol version differs from ours; the message
/// names both versions and the sender.
void check_version(const v1::Envelope& env);

/// Validates the payload: every array has the length its declared count implies, counts
/// are within kMaxCount, grids are well formed. Throws ProtocolError naming the field.
/// `finite`: arrays (by their data pointer) whose values the caller has already checked
/// with all_finite, e.g. the transport while it copied them in; they are not scanned again.
void validate(const v1::Envelope& env, std::span<const double* const> finite = {});

/// True if no value is NaN or infinite (a branch-free scan, vectorised).
[[nodiscard]] bool all_finite(const double* values, std::size_t n);

/// Validators for single payloads (used by validate and directly in tests).
void validate(const v1::ParticleState& m, const std::string& path = "particle_state",
              std::span<const double* const> finite = {});
void validate(const v1::GridDescriptor& m, const std::string& path = "grid");
void validate(const v1::GasFields& m, const std::string& path = "gas_fields",
              std::span<const double* const> finite = {});
void validate(const v1::DemAdvance& m, const std::string& path = "dem_advance",
              std::span<const double* const> finite = {});
void validate(const v1::CfdAdvance& m, const std::string& path = "cfd_advance");
void validate(const v1::DryingAdvance& m, const std::string& path = "drying_advance");
void validate(const v1::DryingState& m, const std::string& path = "drying_state");

/// Text a peer sent (a name, an error message, a host) made safe to write into a log:
/// control characters (a newline would start a forged log line), backslashes and bytes that
/// are not valid UTF-8 are written as escapes (\n, \t, \\, \xNN); at most `max` bytes of
/// `text` are kept, then "...(N bytes)".
[[nodiscard]] std::string printable(std::string_view text, std::size_t max = 300);

/// Number of cells of a (validated) grid.
[[nodiscard]] std::uint64_t cell_count(const v1::GridDescriptor& grid);
/// A per-cell array of a CfdAdvance or GasFields: its field name and values.
struct CellArray {
  std::string name;                                 ///< e.g. "gas_fraction"
  google::protobuf::RepeatedField<double>* values;  ///< in the message
};

/// The per-cell arrays of a CfdAdvance or GasFields (every repeated double field of these
/// two is one: 1 or 3 values per cell), in field order, empty ones included. The one place
/// that knows which fields travel per cell: the coupler deals them out to the gas ranks and
/// puts the ranks' replies together, cfd-node's ranks gather and cut them.
[[nodiscard]] std::vector<CellArray> cell_arrays(google::protobuf::Message& m);

/// Number of cells of whole z-planes `planes` of a (validated) grid (one gas rank's).
[[nodiscard]] std::uint64_t cell_count(const v1::GridDescriptor& grid,
                                       const v1::PlaneRange& planes);

}  // namespace wurster::messages
