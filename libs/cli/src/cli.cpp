#include "wurster/cli/cli.hpp"

#include <algorithm>
#include <iostream>

namespace wurster::cli {
namespace {

// "wurster run": the names from the top app down to the last subcommand that was parsed,
// whose --help the error message points at.
std::string command_path(const CLI::App& app) {
  std::string path = app.get_name();
  const CLI::App* at = &app;
  for (;;) {
    const auto subs = at->get_subcommands();  // the parsed ones, in order
    if (subs.empty()) {
      break;
    }
    at = subs.back();
    path += " " + at->get_name();
  }
  return path;
}

std::optional<int> answer(const CLI::App& app, const CLI::ParseError& e, std::ostream& out,
                          std::ostream& err) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
    // --help or --help-all (the text comes from the app), --version (from the exception).
    if (dynamic_cast<const CLI::CallForHelp*>(&e) != nullptr ||
        dynamic_cast<const CLI::CallForAllHelp*>(&e) != nullptr) {
      // help() descends into the subcommands that were parsed ("Usage: wurster run ...").
      out << app.help("", dynamic_cast<const CLI::CallForAllHelp*>(&e) != nullptr
                              ? CLI::AppFormatMode::All
                              : CLI::AppFormatMode::Normal);
    } else {
      out << e.what() << "\n";
    }
    out.flush();
    return 0;
  }
  const std::string path = command_path(app);
  err << path << ": " << e.what() << "\nsee '" << path << " --help' for the options\n";
  return kExitUsage;
}

}  // namespace

void init(CLI::App& app) {
  app.set_version_flag("--version", app.get_name() + " " + version(),
                       "Print the version (project version and git revision) and exit");
  app.get_formatter()->column_width(32);
}

CLI::Option* add_set(CLI::App& app, std::vector<std::string>& sets) {
  return app
      .add_option("--set", sets,
                  "Override one config key after the file is read, e.g. --set "
                  "run.end_time=0.1 (repeatable; later ones win; `wurster config-reference` "
                  "lists the keys)")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->take_all()
      ->allow_extra_args(false)
      ->check(CLI::Validator(
          [](const std::string& kv) -> std::string {
            const auto eq = kv.find('=');
            return eq == std::string::npos || eq == 0 ? "'" + kv + "' is not KEY=VALUE"
                                                      : std::string();
          },
          ""));
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return answer(app, e, std::cout, std::cerr);
  }
  return std::nullopt;
}

std::optional<int> parse(CLI::App& app, std::vector<std::string> args, std::ostream& out,
                         std::ostream& err) {
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments last first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return answer(app, e, out, err);
  }
  return std::nullopt;
}

}  // namespace wurster::cli
