#pragma once
// What every node process shares: command line, handshake, request loop, heartbeats,
// clean stop on SIGINT/SIGTERM, exit codes. A node implements NodeLogic; its main() declares
// the node options (add_node_options) on its command line (libs/cli), parses, and calls
// run_node().

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "wurster/config/schema.hpp"
#include "wurster/transport/channel.hpp"
#include "wurster/v1/wurster.pb.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace wurster::node {

/// Exit codes shared by all Wurster processes.
enum ExitCode : int {
  kExitOk = 0,            ///< finished (Shutdown received / end time reached)
  kExitFailure = 1,       ///< the work failed (error message printed)
  kExitUsage = 2,         ///< bad command line or config
  kExitPeerLost = 3,      ///< another process crashed or hung
  kExitInterrupted = 130  ///< stopped by SIGINT/SIGTERM
};

/// A request the node cannot serve (bad ids, inconsistent sizes); sent back as Error.
class NodeError : public std::runtime_error {
 public:
  NodeError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  /// Offending field path, or "".
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A solver's phase timings: (phase name, seconds spent in it since the solver was built),
/// as the solvers' phase_seconds() return them (DemSolver, FvSolver).
using PhaseSeconds = std::vector<std::pair<std::string, double>>;

/// Adds `after - before`, per phase name, to reply.phase_seconds: the step's own share of
/// each phase (the coupler sums them beside busy_seconds). A phase missing from `before`
/// counts from 0; negative differences (a solver that reset its counters) count as 0.
void add_phase_seconds(v1::Envelope& reply, const PhaseSeconds& before, const PhaseSeconds& after);

/// The part of a node that differs between roles.
class NodeLogic {
 public:
  virtual ~NodeLogic() = default;
  /// Role this node plays.
  [[nodiscard]] virtual v1::Role role() const = 0;
  /// Capabilities announced in Hello, e.g. "backend:prescribed".
  [[nodiscard]] virtual std::vector<std::string> capabilities() const = 0;
  /// This process's rank within its role and the role's rank count, announced in Hello
  /// (a DEM over MPI ranks: each rank is a node of its own); 0 of 1 by default.
  [[nodiscard]] virtual std::uint32_t rank() const { return 0; }
  [[nodiscard]] virtual std::uint32_t rank_count() const { return 1; }
  /// Builds the node's state from the run config; returns its initial data.
  virtual v1::Ready init(const config::Config& cfg) = 0;
  /// Serves one advance request; returns the reply (payload only; header filled by caller).
  virtual v1::Envelope handle(const v1::Envelope& request) = 0;
  /// Writes the node's whole state into the existing checkpoint folder `dir`, each file
  /// atomically (node::StateWriter); returns the file names. Default: NodeError (the
  /// node cannot checkpoint).
  virtual std::vector<std::string> checkpoint(const std::string& dir);
  /// Called after init() on a restart: replaces the state by the one checkpoint() saved
  /// in `dir` and returns the Ready of the restored state. Default: NodeError.
  virtual v1::Ready restore(const std::string& dir);

  /// The channel the replies of handle() go out on, set by serve() while it serves (null
  /// when handle() is called directly, as in tests): handle() may write the large arrays of
  /// its reply straight into its place() room, so that sending copies nothing.
  transport::NodeChannel* reply_channel = nullptr;
};

/// Serves requests on an open channel until Shutdown (returns kExitOk), a lost coupler
/// (kExitPeerLost), an error (kExitFailure) or `stop` becoming true (kExitInterrupted).
/// Performs the handshake first. Messages go to stderr prefixed with the node name.
int serve(transport::NodeChannel& channel, NodeLogic& logic, const std::string& name,
          const std::atomic<bool>& stop, double connect_timeout_s = 30.0);

/// The command line of a node that connects to a coupler (add_node_options).
struct NodeOptions {
  std::string endpoint;  ///< --connect (required to serve)
  std::string key_file;  ///< --key FILE
  int key_fd = -1;       ///< --key-fd FD (hidden: the launcher's)
  transport::ChannelOptions
      channel;  ///< --name, heartbeats, --no-shared-memory; role set by run_node
};

/// Declares the node options on `app` (libs/cli): --connect ENDPOINT, --key FILE, --name,
/// --heartbeat-interval S, --heartbeat-timeout S, --connect-timeout S, --no-shared-memory
/// (and the hidden --key-fd, --protocol-version). Returns the --connect option.
CLI::Option* add_node_options(CLI::App& app, NodeOptions& options);

/// The standalone mode of a node's command line (add_standalone_options).
struct StandaloneOptions {
  std::string config;             ///< --standalone CONFIG
  std::string output;             ///< --output DIR
  std::vector<std::string> sets;  ///< --set KEY=VALUE, in order
  CLI::Option* flag = nullptr;    ///< the --standalone option (true when given)
};

/// Declares --standalone CONFIG (help text `doc`; excludes `connect`), --output DIR and
/// --set (both need --standalone) on `app`.
void add_standalone_options(CLI::App& app, StandaloneOptions& options, CLI::Option* connect,
                            const std::string& doc);

/// After parsing: true when --standalone was given without --output (then it has said so
/// on stderr, naming `program`; the caller exits with kExitUsage).
bool standalone_lacks_output(const StandaloneOptions& options, const std::string& program);

/// A node's main after parsing: installs SIGINT/SIGTERM handlers, reads the key, connects
/// to options.endpoint and serves (exit code as serve(); kExitUsage without --connect or
/// for a bad key).
int run_node(NodeOptions options, NodeLogic& logic);

/// What a node's executable is: its name ("dem-node"), --help text, the doc of its
/// --standalone option, and what it runs alone and served.
struct NodeMain {
  std::string name;            ///< program name, also the channel's name
  std::string description;     ///< --help text
  std::string standalone_doc;  ///< doc of --standalone
  /// --standalone CONFIG --output DIR [--set ...]: the exit code.
  std::function<int(const StandaloneOptions&)> standalone;
  /// --connect ENDPOINT: builds the node and serves it (usually through run_node).
  std::function<int(const NodeOptions&)> serve;
};

/// The whole main of a node: ignores SIGPIPE (a write to a gone reader fails with EPIPE and
/// is reported instead of killing the process), parses the command line (node options and
/// standalone mode), runs one of the two, and reports what escapes them as
/// "[NAME] error: WHAT" with kExitFailure.
int node_main(int argc, char** argv, const NodeMain& node);

}  // namespace wurster::node
