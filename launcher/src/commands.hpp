#pragma once
// The subcommands of `wurster`, on CLI11 (libs/cli). One function per subcommand:
//
//   Command add_NAME_command(CLI::App& wurster);
//
// adds the subcommand (`wurster.add_subcommand("NAME", "one line for wurster --help")`),
// declares its options and positionals on it, bound to an options struct owned by a
// std::shared_ptr that the returned Command's `run` captures, and returns {subcommand, run}.
// main_entry (launcher.cpp) calls `run` of the one subcommand that was given, after the
// whole command line parsed. `wurster NAME --help` lists the options with no more code.
// Use cli::add_set(*sub, options->sets) where the subcommand reads a config, and
// load_with_overrides (launcher.hpp) to read it with every check the run makes.
//
// To add a subcommand: write its function in launcher/src/NAME.cpp (add the file to
// launcher/CMakeLists.txt), declare it below, and add one line to the list in
// main_entry. Errors: throw config::ConfigError (printed as "wurster: config error: ...",
// exit 2), std::invalid_argument (a usage error, exit 2) or any other exception (exit 1);
// or return the exit status.

#include <CLI/CLI.hpp>
#include <functional>

namespace wurster::launcher {

/// One subcommand: its CLI11 app and what runs it once the command line parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_run_command(CLI::App& wurster);               ///< wurster run (launcher.cpp)
Command add_check_command(CLI::App& wurster);             ///< wurster check (launcher.cpp)
Command add_sweep_command(CLI::App& wurster);             ///< wurster sweep (sweep.cpp)
Command add_repair_command(CLI::App& wurster);            ///< wurster repair (launcher.cpp)
Command add_config_reference_command(CLI::App& wurster);  ///< (launcher.cpp)
Command add_keys_command(CLI::App& wurster);              ///< wurster keys (launcher.cpp)
Command add_study_command(CLI::App& wurster);             ///< wurster study (study.cpp)
Command add_slurm_command(CLI::App& wurster);             ///< wurster slurm (slurm.cpp)
Command add_prepare_command(CLI::App& wurster);           ///< wurster prepare (slurm.cpp)
/// wurster geometry export (geometry_export.cpp): a subcommand with its own subcommand;
/// the Command's app is the leaf ("export").
Command add_geometry_command(CLI::App& wurster);

}  // namespace wurster::launcher
