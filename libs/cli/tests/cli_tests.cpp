// The shared command line (libs/cli): what every executable's --help, --version, --set and
// bad-option handling rests on.
#include <gtest/gtest.h>

#include <sstream>

#include "wurster/cli/cli.hpp"

namespace cli = wurster::cli;

namespace {

struct Parsed {
  std::optional<int> rc;
  std::string out, err;
};

Parsed run(CLI::App& app, const std::vector<std::string>& args) {
  std::ostringstream out, err;
  Parsed p;
  p.rc = cli::parse(app, args, out, err);
  p.out = out.str();
  p.err = err.str();
  return p;
}

}  // namespace

TEST(Cli, VersionIsTheProjectVersionAndItPrintsWithTheName) {
  // WURSTER_TEST_PROJECT_VERSION: CMakeLists.txt's project(VERSION), passed by the build.
  EXPECT_EQ(cli::version().rfind(WURSTER_TEST_PROJECT_VERSION, 0), 0u) << cli::version();
  CLI::App app{"test program", "prog"};
  cli::init(app);
  const auto p = run(app, {"--version"});
  ASSERT_TRUE(p.rc.has_value());
  EXPECT_EQ(*p.rc, 0);
  EXPECT_EQ(p.out, "prog " + cli::version() + "\n");
}

TEST(Cli, HelpListsTheOptionsAndExitsZero) {
  CLI::App app{"test program", "prog"};
  cli::init(app);
  std::vector<std::string> sets;
  cli::add_set(app, sets);
  std::string output;
  app.add_option("--output", output, "where to write");
  const auto p = run(app, {"--help"});
  ASSERT_TRUE(p.rc.has_value());
  EXPECT_EQ(*p.rc, 0);
  for (const char* word :
       {"--help", "--version", "--set", "KEY=VALUE", "--output", "test program"}) {
    EXPECT_NE(p.out.find(word), std::string::npos) << word << " in\n" << p.out;
  }
  EXPECT_TRUE(p.err.empty());
}

TEST(Cli, UnknownOptionExitsTwoPointingAtHelp) {
  CLI::App app{"test program", "prog"};
  cli::init(app);
  const auto p = run(app, {"--bogus"});
  ASSERT_TRUE(p.rc.has_value());
  EXPECT_EQ(*p.rc, cli::kExitUsage);
  EXPECT_NE(p.err.find("--bogus"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("see 'prog --help'"), std::string::npos) << p.err;
}

TEST(Cli, SubcommandErrorPointsAtTheSubcommandsHelp) {
  CLI::App app{"test program", "prog"};
  cli::init(app);
  auto* sub = app.add_subcommand("run", "run it");
  std::string config;
  sub->add_option("CONFIG", config, "the config")->required();
  const auto bad = run(app, {"run", "a.yaml", "--bogus"});
  ASSERT_TRUE(bad.rc.has_value());
  EXPECT_EQ(*bad.rc, cli::kExitUsage);
  EXPECT_NE(bad.err.find("see 'prog run --help'"), std::string::npos) << bad.err;
  CLI::App app2{"test program", "prog"};
  cli::init(app2);
  auto* sub2 = app2.add_subcommand("run", "run it");
  sub2->add_option("CONFIG", config, "the config file")->required();
  const auto help = run(app2, {"run", "--help"});
  ASSERT_TRUE(help.rc.has_value());
  EXPECT_EQ(*help.rc, 0);
  EXPECT_NE(help.out.find("the config file"), std::string::npos) << help.out;
}

TEST(Cli, SetIsRepeatableKeepsOrderAndTakesOneValueEach) {
  CLI::App app{"test program", "prog"};
  cli::init(app);
  std::vector<std::string> sets;
  cli::add_set(app, sets);
  std::string config;
  app.add_option("CONFIG", config, "the config")->required();
  const auto p = run(app, {"--set", "a.b=1", "--set", "a.b=2", "run.yaml", "--set", "c=x=y"});
  EXPECT_FALSE(p.rc.has_value()) << p.err;
  EXPECT_EQ(sets, (std::vector<std::string>{"a.b=1", "a.b=2", "c=x=y"}));
  EXPECT_EQ(config, "run.yaml");  // not taken as a second --set value
}

TEST(Cli, SetWithoutEqualsIsRefusedNamingTheOption) {
  CLI::App app{"test program", "prog"};
  cli::init(app);
  std::vector<std::string> sets;
  cli::add_set(app, sets);
  const auto p = run(app, {"--set", "run.end_time"});
  ASSERT_TRUE(p.rc.has_value());
  EXPECT_EQ(*p.rc, cli::kExitUsage);
  EXPECT_NE(p.err.find("--set"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("'run.end_time' is not KEY=VALUE"), std::string::npos) << p.err;
}
