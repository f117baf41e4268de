#include "arg_parser.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <utility>

#include "commands.h"

namespace trajrt::cli {
namespace {

// Thrown from an option's callback (CLI11 runs it as soon as it reads the option,
// trigger_on_parse) to stop parsing there: the first problem in argument order wins.
struct EndParse {
  std::function<int()> action;
};
struct BadValue {
  std::string message;
};

using Fields = std::initializer_list<std::pair<std::string_view, std::string>>;

// `format` with each "{key}" of `fields` replaced, in one pass (a value that itself
// reads "{arg}" stays as given).
std::string expand(std::string_view format, Fields fields) {
  std::string out;
  for (size_t i = 0; i < format.size();) {
    const auto field = std::find_if(fields.begin(), fields.end(),
                                    [&](const auto& f) { return format.substr(i, f.first.size()) == f.first; });
    if (field == fields.end()) {
      out += format[i++];
    } else {
      out += field->second;
      i += field->first.size();
    }
  }
  return out;
}

// "--output" of "-o,--output": how messages name an option.
std::string long_name(std::string_view names) {
  const size_t at = names.find("--");
  return std::string(at == std::string_view::npos ? names : names.substr(at));
}

// The number readers take what strtol/strtod take (leading blanks, a sign) but only
// as the whole string, in base 10, and refuse overflow.
bool read_long(const std::string& s, long lo, long hi, long& out) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE || x < lo || x > hi) return false;
  out = x;
  return true;
}

bool read_unsigned(const std::string& s, uint64_t& out) {
  const size_t first = s.find_first_not_of(" \t\n\v\f\r");
  if (first != std::string::npos && s[first] == '-') return false;  // strtoull would wrap it around
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE) return false;
  out = static_cast<uint64_t>(x);
  return true;
}

bool read_fraction(const std::string& s, double& out) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !(x >= 0.0 && x < 1.0)) return false;  // NaN fails too
  out = x;
  return true;
}

}  // namespace

ArgParser::ArgParser(const char* command, void (*print_help)(std::ostream&), const UsageErrors& errors)
    : app_(std::make_unique<CLI::App>("", command)),
      prefix_(*command ? std::string("trajrt ") + command + ": " : "trajrt: "),
      print_help_(print_help),
      errors_(errors) {
  app_->set_help_flag();  // the command's own text, below
  app_->allow_extras();   // unknown arguments are collected, and reported in order
  ending_flag("-h,--help", [print_help] {
    print_help(std::cout);
    return kExitOk;
  });
}

ArgParser::~ArgParser() = default;

void ArgParser::add_flag(const char* names, std::function<void()> on_flag) {
  app_->add_flag_callback(names,
                          [this, on_flag = std::move(on_flag)] {
                            note_option();
                            on_flag();
                          })
      ->trigger_on_parse();
}

void ArgParser::add_value(const char* names, std::function<void(const std::string&)> store) {
  app_->add_option_function<std::string>(names,
                                         [this, store = std::move(store)](const std::string& v) {
                                           note_option();
                                           store(v);
                                         })
      ->trigger_on_parse();
}

void ArgParser::note_option() {
  if (app_->remaining_size() > 0) option_after_unknown_ = true;
}

void ArgParser::flag(const char* names, bool& out) {
  add_flag(names, [&out] { out = true; });
}

void ArgParser::ending_flag(const char* names, std::function<int()> action) {
  add_flag(names, [action = std::move(action)] { throw EndParse{action}; });
}

void ArgParser::text(const char* names, std::string& out, bool* given) {
  add_value(names, [&out, given](const std::string& v) {
    out = v;
    if (given) *given = true;
  });
}

void ArgParser::integer(const char* names, long& out, long lo, long hi, const char* error, bool* given) {
  add_value(names, [&out, lo, hi, error, given, name = long_name(names)](const std::string& v) {
    if (!read_long(v, lo, hi, out))
      throw BadValue{
          expand(error, {{"{arg}", name}, {"{value}", v}, {"{lo}", std::to_string(lo)}, {"{hi}", std::to_string(hi)}})};
    if (given) *given = true;
  });
}

void ArgParser::unsigned_integer(const char* names, uint64_t& out, const char* error) {
  add_value(names, [&out, error, name = long_name(names)](const std::string& v) {
    if (!read_unsigned(v, out)) throw BadValue{expand(error, {{"{arg}", name}, {"{value}", v}})};
  });
}

void ArgParser::fraction(const char* names, double& out, const char* error) {
  add_value(names, [&out, error, name = long_name(names)](const std::string& v) {
    if (!read_fraction(v, out)) throw BadValue{expand(error, {{"{arg}", name}, {"{value}", v}})};
  });
}

void ArgParser::positional(const char* name, std::string& out) {
  app_->add_option(name, out);
  has_positional_ = true;
}

void ArgParser::stop_at_first_word() {
  app_->prefix_command();
  stop_at_first_word_ = true;
}

std::optional<int> ArgParser::parse(int argc, char** argv) {
  // An unknown argument read before the point where parsing stopped came first.
  auto earlier_unknown = [&] { return !app_->remaining().empty(); };
  try {
    app_->parse(argc, argv);
  } catch (const EndParse& end) {
    return earlier_unknown() ? unknown_argument(argc, argv) : end.action();
  } catch (const BadValue& bad) {
    if (earlier_unknown()) return unknown_argument(argc, argv);
    std::cerr << prefix_ << bad.message << "\n";
    return kExitUsage;
  } catch (const CLI::ParseError& e) {
    if (earlier_unknown()) return unknown_argument(argc, argv);
    // CLI11 takes an option's value whatever it looks like, so a value is missing
    // only when its option is the last argument.
    const CLI::Option* last = argc > 1 ? app_->get_option_no_throw(argv[argc - 1]) : nullptr;
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && last && last->get_type_size_min() > 0)
      return fail(errors_.missing_value, argv[argc - 1]);
    std::cerr << prefix_ << e.what() << "\n";  // e.g. a value given to a flag: --json=maybe
    return kExitUsage;
  }
  if (!stop_at_first_word_ && earlier_unknown()) return unknown_argument(argc, argv);
  return std::nullopt;
}

std::vector<std::string> ArgParser::rest() const { return app_->remaining(); }

int ArgParser::fail(const UsageMessage& message, std::string_view arg) const {
  std::cerr << prefix_ << expand(message.format ? message.format : "", {{"{arg}", std::string(arg)}}) << "\n";
  if (message.with_usage) print_help_(std::cerr);
  return kExitUsage;
}

int ArgParser::unknown_argument(int argc, char** argv) const {
  const std::string first = app_->remaining().front();
  // The hand-written parsers of plot and bench took every unknown option for one
  // with a value: their message depends on whether it was the last argument.
  const bool last = app_->remaining_size() == 1 && !option_after_unknown_ && first == argv[argc - 1];
  const bool word = has_positional_ && (first.empty() || first[0] != '-');
  if (last && errors_.unknown_last.format) return fail(errors_.unknown_last, first);
  if (word && errors_.extra_word.format) return fail(errors_.extra_word, first);
  return fail(errors_.unknown, first);
}

}  // namespace trajrt::cli
