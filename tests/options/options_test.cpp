// The command-line layer (pomnet/options/options.hpp): conventions, value
// checks, durations, HOST:PORT, lists, choices, help with defaults, exit codes.
#include "pomnet/options/options.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace pomnet::options {
namespace {

Outcome run(CLI::App& app, const std::vector<const char*>& args) {
  std::vector<const char*> argv{"prog"};
  argv.reserve(args.size() + 1);
  for (const char* a : args) argv.push_back(a);
  return try_parse(app, static_cast<int>(argv.size()), argv.data());
}

enum class Mode { kFast, kSlow };

struct Table {
  int threads = 1;
  double rate = 1;
  double seconds = 2;
  std::string name = "x";
  std::string addr;
  std::vector<std::string> topics{"a", "b"};
  Mode mode = Mode::kFast;
  bool flag = false;
  std::vector<std::string> files;
  std::string parsed;
};

void add(CLI::App& app, Table& t) {
  setup(app, "FILE... [options]", "A footer line.");
  app.add_option("files", t.files, "input files")->option_text("FILE...");
  app.add_option("--threads", t.threads, "threads")->option_text("N")->check(whole(1, 64));
  app.add_option("--rate", t.rate, "speed factor")->option_text("R")->check(positive());
  add_seconds(app, "--wait", t.seconds, "how long to wait", 0, 60);
  app.add_option("--name", t.name, "a name")->option_text("NAME")->check(one_of({"x", "y"}));
  app.add_option("--to", t.addr, "where to send")->option_text("HOST:PORT")->check(host_port());
  add_list(app, "--topics", "a,b", t.topics, "topics");
  add_choice(app, "--mode", t.mode, {{"fast", Mode::kFast}, {"slow", Mode::kSlow}}, "how");
  app.add_flag("--flag", t.flag, "a flag");
  add_parsed(
      app, "--even", "N", "an even number",
      [&t](const std::string& v) {
        if (v.empty() || (v.back() - '0') % 2 != 0) return Status::error("needs an even number, not '" + v + "'");
        t.parsed = v;
        return Status::ok_status();
      },
      "none");
}

TEST(Options, ParsesEveryKindOfOption) {
  CLI::App app{"Test.", "prog"};
  Table t;
  add(app, t);
  const auto r = run(app, {"f1", "--threads", "8", "--rate", "2.5", "--wait", "250ms", "--name", "y", "--to",
                           "127.0.0.1:9000", "--topics", "t1,,t2", "--mode", "slow", "--flag", "--even", "42", "f2"});
  ASSERT_EQ(r.kind, Outcome::Kind::kGoOn) << r.text;
  EXPECT_EQ(r.exit_code(), kExitOk);
  EXPECT_EQ(t.threads, 8);
  EXPECT_DOUBLE_EQ(t.rate, 2.5);
  EXPECT_DOUBLE_EQ(t.seconds, 0.25);
  EXPECT_EQ(t.name, "y");
  EXPECT_EQ(t.addr, "127.0.0.1:9000");
  EXPECT_EQ(t.topics, (std::vector<std::string>{"t1", "t2"}));
  EXPECT_EQ(t.mode, Mode::kSlow);
  EXPECT_TRUE(t.flag);
  EXPECT_EQ(t.parsed, "42");
  EXPECT_EQ(t.files, (std::vector<std::string>{"f1", "f2"}));
}

TEST(Options, BadValuesGiveExit2AndOneLineNamingTheOption) {
  const std::vector<std::pair<std::vector<const char*>, std::string>> cases = {
      {{"--threads", "0"}, "--threads"},
      {{"--threads", "2x"}, "--threads"},
      {{"--threads", "65"}, "--threads"},
      {{"--threads"}, "--threads needs a value"},
      {{"--rate", "0"}, "--rate"},
      {{"--rate", "fast"}, "--rate"},
      {{"--wait", "soon"}, "--wait"},
      {{"--wait", "2h"}, "--wait"},
      {{"--wait", "3parsecs"}, "--wait"},
      {{"--name", "z"}, "--name"},
      {{"--to", "nohost"}, "--to"},
      {{"--to", "h:70000"}, "--to"},
      {{"--topics", ","}, "--topics"},
      {{"--mode", "medium"}, "--mode"},
      {{"--even", "3"}, "--even: needs an even number"},
      {{"--bogus"}, "--bogus"},
  };
  for (const auto& [args, want] : cases) {
    CLI::App app{"Test.", "prog"};
    Table t;
    add(app, t);
    const auto r = run(app, args);
    EXPECT_EQ(r.kind, Outcome::Kind::kError) << want;
    EXPECT_EQ(r.exit_code(), kExitUsage) << want;
    EXPECT_NE(r.text.find(want), std::string::npos) << want << ": " << r.text;
    EXPECT_EQ(r.text.find('\n'), std::string::npos) << r.text;
  }
}

TEST(Options, AnUnknownOptionIsNamedBeforeAMissingRequiredOne) {
  CLI::App app{"", "prog"};
  setup(app);
  std::string room;
  app.add_option("--room", room, "room")->required();
  auto r = run(app, {"--rooom", "x"});
  EXPECT_EQ(r.kind, Outcome::Kind::kError);
  EXPECT_NE(r.text.find("--rooom"), std::string::npos) << r.text;
  CLI::App again{"", "prog"};
  setup(again);
  again.add_option("--room", room, "room")->required();
  r = run(again, {});
  EXPECT_NE(r.text.find("--room is required"), std::string::npos) << r.text;
}

TEST(Options, HelpListsEveryOptionWithItsDefaultAndTheExitCodes) {
  CLI::App app{"Test description.", "prog"};
  Table t;
  add(app, t);
  const auto r = run(app, {"--threads", "3", "--help"});
  ASSERT_EQ(r.kind, Outcome::Kind::kHelp);
  EXPECT_EQ(r.exit_code(), kExitOk);
  const std::string& h = r.text;
  EXPECT_EQ(h.rfind("usage: prog FILE... [options]\n", 0), 0u) << h;
  for (const char* text : {"Test description.", "--threads N", "(default 1)", "--rate R", "--wait S",
                           "(default 2)", "--name NAME", "(default x)", "--to HOST:PORT", "--topics a,b",
                           "(default a,b)", "--mode fast|slow", "(default fast)", "--flag", "--even N",
                           "(default none)", "-h,--help", "--version", "A footer line.", "Exit codes:",
                           "2  bad command line", "3  bad configuration", "4  a live source"}) {
    EXPECT_NE(h.find(text), std::string::npos) << text << "\n" << h;
  }
  // A flag has no default shown; the help equals help().
  EXPECT_EQ(h.find("a flag (default"), std::string::npos) << h;
  CLI::App again{"Test description.", "prog"};
  Table t2;
  add(again, t2);
  EXPECT_EQ(help(again), h);
}

TEST(Options, VersionIsPrinted) {
  CLI::App app{"", "prog"};
  setup(app);
  const auto r = run(app, {"--version"});
  EXPECT_EQ(r.kind, Outcome::Kind::kVersion);
  EXPECT_EQ(r.exit_code(), kExitOk);
  EXPECT_NE(r.text.find("prog (pomnet "), std::string::npos) << r.text;
}

TEST(Options, SecondsFromText) {
  EXPECT_DOUBLE_EQ(*seconds_from_text("1.5"), 1.5);
  EXPECT_DOUBLE_EQ(*seconds_from_text("1.5s"), 1.5);
  EXPECT_DOUBLE_EQ(*seconds_from_text("200ms"), 0.2);
  EXPECT_DOUBLE_EQ(*seconds_from_text("20us"), 20e-6);
  EXPECT_DOUBLE_EQ(*seconds_from_text("2m"), 120);
  EXPECT_DOUBLE_EQ(*seconds_from_text("2min"), 120);
  EXPECT_DOUBLE_EQ(*seconds_from_text("1h"), 3600);
  EXPECT_FALSE(seconds_from_text("").ok());
  EXPECT_FALSE(seconds_from_text("ms").ok());
  EXPECT_FALSE(seconds_from_text("5 parsecs").ok());
}

TEST(Options, ValidatorsOnTheirOwn) {
  auto check = [](const CLI::Validator& v, std::string s) { return v(s).empty(); };
  EXPECT_TRUE(check(whole(-5, 5), "-5"));
  EXPECT_FALSE(check(whole(-5, 5), "6"));
  EXPECT_FALSE(check(whole(0, 9), "1.0"));
  EXPECT_TRUE(check(number(0, 1, true), "1"));
  EXPECT_FALSE(check(number(0, 1, true), "0"));
  EXPECT_TRUE(check(number(0, 1), "0"));
  EXPECT_FALSE(check(number(0, 1), "nan"));
  EXPECT_TRUE(check(non_negative(), "0"));
  EXPECT_FALSE(check(positive(), "0"));
  EXPECT_TRUE(check(host_port(), "gateway.local:5000"));
  EXPECT_FALSE(check(host_port(), ":5000"));
  EXPECT_FALSE(check(existing_file(), "/nonexistent/file"));
  EXPECT_TRUE(check(existing_file(), POMNET_SOURCE_DIR "/CMakeLists.txt"));
}

}  // namespace
}  // namespace pomnet::options
