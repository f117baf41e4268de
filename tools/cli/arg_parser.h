// ArgParser: the one way a `trajrt` command reads its arguments. CLI11 (Debian
// libcli11-dev) does the parsing (options, values, `--`, `--name=value`); this
// wrapper keeps trajrt's interface as it was before CLI11, which scripts and the
// CLI tests rely on (tests/cli/usage/*.txt pin it byte for byte):
//   - no CLI11 help or formatter: `--help`/`-h` prints the command's own usage text
//     to stdout and exits 0;
//   - the first problem in argument order wins, as in the hand-written parsers it
//     replaced: `--help` after an unknown option is the unknown option's error, a bad
//     number before `--help` is the number's error;
//   - every usage error is one line on stderr, "trajrt COMMAND: ...", with the wording
//     the command chose (UsageErrors), and exit status 2 (kExitUsage);
//   - numbers are read in base 10 only (CLI11's own conversion would take 0x10 and
//     read 010 as octal), whole strings, within the option's range.
// A new flag is one line in its command: p.text("--name", variable) and the like.
// Parsing allocates (it runs before any predictor exists); CLI11 stays inside
// arg_parser.cpp, the only file that includes it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
}

namespace trajrt::cli {

// One usage error's wording. In `format`, "{arg}" stands for the argument as given.
struct UsageMessage {
  const char* format = nullptr;  // nullptr: the message falls back (see UsageErrors)
  bool with_usage = false;       // then print the command's usage text to stderr too
};

// How a command words the errors ArgParser finds.
struct UsageErrors {
  UsageMessage unknown;        // an argument that names no option (or a word where none is taken)
  UsageMessage unknown_last;   // ... when it is the last argument (unset: `unknown`)
  UsageMessage extra_word;     // a word after the positional arguments are filled (unset: `unknown`)
  UsageMessage missing_value;  // an option that takes a value, given last without one
};

class ArgParser {
 public:
  // `command` names the command in messages ("trajrt predict: ..."); "" for the
  // top-level `trajrt` ("trajrt: ..."). `print_help` writes the usage text.
  ArgParser(const char* command, void (*print_help)(std::ostream&), const UsageErrors& errors);
  ~ArgParser();
  ArgParser(const ArgParser&) = delete;
  ArgParser& operator=(const ArgParser&) = delete;

  // Options. `names` as CLI11 spells them: "--model", "-o,--output". `given`, when
  // not null, is set to true when the option appears. A repeated option keeps its
  // last value. In the `error` formats "{arg}" is the option's long name, "{value}"
  // the value as given, "{lo}" and "{hi}" the range.
  void flag(const char* names, bool& out);
  void text(const char* names, std::string& out, bool* given = nullptr);
  // A base-10 integer in [lo, hi].
  void integer(const char* names, long& out, long lo, long hi, const char* error, bool* given = nullptr);
  // A base-10 integer in [0, 2^64).
  void unsigned_integer(const char* names, uint64_t& out, const char* error);
  // A number in [0, 1).
  void fraction(const char* names, double& out, const char* error);
  // The next word that is not an option.
  void positional(const char* name, std::string& out);
  // An option that ends parsing when it is reached: parse() returns action()'s exit
  // status (as --help does).
  void ending_flag(const char* names, std::function<int()> action);
  // Parse only up to the first word: it and everything after it are left to rest()
  // (the top-level `trajrt`, whose first word is the command).
  void stop_at_first_word();

  // Parses argv[1..argc) (argv[0] is the command's name). Returns no value when the
  // command should go on; otherwise the exit status, after --help printed the usage
  // text (0) or a usage error was reported (2).
  std::optional<int> parse(int argc, char** argv);
  // With stop_at_first_word: the arguments from the first word on.
  std::vector<std::string> rest() const;
  // Reports `message` about `arg` as parse() reports usage errors; returns kExitUsage.
  int fail(const UsageMessage& message, std::string_view arg) const;

 private:
  // Every option is added through these two: CLI11 runs the callback as soon as it
  // reads the option (trigger_on_parse), after note_option().
  void add_flag(const char* names, std::function<void()> on_flag);
  void add_value(const char* names, std::function<void(const std::string&)> store);
  // Records whether an option was read after an unknown argument (see unknown_argument).
  void note_option();
  int unknown_argument(int argc, char** argv) const;

  std::unique_ptr<CLI::App> app_;
  std::string prefix_;  // "trajrt predict: "
  void (*print_help_)(std::ostream&);
  UsageErrors errors_;
  bool has_positional_ = false;
  bool stop_at_first_word_ = false;
  bool option_after_unknown_ = false;
};

}  // namespace trajrt::cli
