#pragma once
// The command line every Wurster executable shares, on CLI11 (Debian libcli11-dev):
//
//   CLI::App app{"what the program does", "dem-node"};
//   cli::init(app);                          // --help, --version
//   std::vector<std::string> sets;
//   cli::add_set(app, sets);                 // --set KEY=VALUE, wherever a config is read
//   app.add_option("--output", out, "...");  // the program's own options (CLI11)
//   if (const auto rc = cli::parse(app, argc, argv)) return *rc;
//
// parse() answers --help and --version on stdout (exit 0) and reports a bad command line
// as CLI11 words it, followed by a pointer to the --help of the (sub)command that was being
// parsed, on stderr (exit 2, kExitUsage). Config errors are not this library's: the
// programs pass the --set list to runconfig::load_run_config, which reports them as
// libs/config does (file:line:key).

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace wurster::cli {

/// Exit status of a bad command line (the value every Wurster process uses, node::kExitUsage).
constexpr int kExitUsage = 2;

/// The one version string of every executable: the project version of CMakeLists.txt, then
/// the git revision the build was made from when known, e.g. "0.1.0 (git 11ec555-dirty)".
[[nodiscard]] std::string version();

/// Gives `app` the common options: --help (CLI11's) and --version, which prints
/// "<app name> <version()>".
void init(CLI::App& app);

/// Adds `--set KEY=VALUE` (repeatable, kept in order: later ones win) to `app`; a value
/// without '=' is a command-line error naming the option.
CLI::Option* add_set(CLI::App& app, std::vector<std::string>& sets);

/// Parses the command line of `app`. Returns nothing when the program should go on, or
/// the exit status when it is done: 0 after --help or --version (printed to `out`), 2
/// after a bad command line (CLI11's message and "see 'NAME --help'" on `err`, NAME the
/// subcommand being parsed).
[[nodiscard]] std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);
/// The same for `args` (without the program name), with the streams given.
[[nodiscard]] std::optional<int> parse(CLI::App& app, std::vector<std::string> args,
                                       std::ostream& out, std::ostream& err);

}  // namespace wurster::cli
