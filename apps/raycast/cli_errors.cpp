// Usage errors that name what was wrong, for every subcommand (cli_errors.hpp).
#include "cli_errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdlib>
#include <map>

#include "cli.hpp"
#include "core/edit_distance.hpp"

namespace raycast::cli {

namespace {

struct Choices {
  std::vector<std::string> words;
  bool ignore_case = false;
};
// Filled while the commands are declared, before parsing; read-only after.
std::map<const CLI::Option*, Choices>& choice_table() {
  static std::map<const CLI::Option*, Choices> table;
  return table;
}
std::map<const CLI::Option*, ValueKind>& kind_table() {
  static std::map<const CLI::Option*, ValueKind> table;
  return table;
}

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "a, b or c".
std::string word_list(const std::vector<std::string>& words) {
  std::string out;
  for (size_t i = 0; i < words.size(); ++i) {
    if (i > 0) out += i + 1 == words.size() ? " or " : ", ";
    out += words[i];
  }
  return out;
}

// Options whose value is a file or a folder, by their long name, and
// options whose value has a shape worth naming. The rest are shown by
// their type (N, NUMBER, VALUE).
const std::map<std::string, std::string, std::less<>> kValueNames = {
    {"output", "FILE"},
    {"depth", "FILE"},
    {"normals", "FILE"},
    {"ids", "FILE"},
    {"values", "FILE"},
    {"save-volume", "FILE"},
    {"clip", "FILE"},
    {"camera-path", "FILE"},
    {"color", "FILE"},
    {"write-textures", "DIR"},
    {"size", "WIDTHxHEIGHT"},
    {"define", "NAME=VALUE"},
    {"origin", "X,Y,Z"},
    {"dir", "DX,DY,DZ"},
    {"raw-spacing", "X,Y,Z"},
    {"raw-size", "NXxNYxNZ"},
    {"camera", "EYE_X,EYE_Y,EYE_Z,CENTER_X,CENTER_Y,CENTER_Z"},
    {"tf", "PRESET|FILE"},
    {"sun", "AZIMUTH,ELEVATION"},
};

bool looks_like_number(std::string_view s) {
  return s.size() >= 2 && s[0] == '-' && ((s[1] >= '0' && s[1] <= '9') || s[1] == '.');
}

// Something the shell passed that CLI11 reads as an option name.
bool looks_like_option(std::string_view s) { return s.size() >= 2 && s[0] == '-' && !looks_like_number(s); }

std::vector<std::string> option_names(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd.get_options()) {
    for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
    for (const std::string& n : o->get_snames()) names.push_back("-" + n);
  }
  return names;
}

std::string what_is_expected(const CLI::Option* opt) {
  const std::vector<std::string>& words = choices_of(opt);
  if (!words.empty()) return word_list(words);
  switch (value_kind(opt)) {
    case ValueKind::kInteger:
      return "a whole number";
    case ValueKind::kUnsigned:
      return "a whole number, 0 or more";
    case ValueKind::kNumber:
      return "a number";
    case ValueKind::kFile:
      return "a file name";
    case ValueKind::kDirectory:
      return "a folder";
    case ValueKind::kText:
    case ValueKind::kNone:
      break;
  }
  return opt->get_type_name();
}

// The value of `flag`, checked as CLI11 will convert it.
void check_value(const CLI::Option* opt, const std::string& flag, const std::string& value) {
  const std::vector<std::string>& words = choices_of(opt);
  if (!words.empty()) {
    const Choices& c = choice_table().at(opt);
    for (const std::string& w : words)
      if (w == value || (c.ignore_case && lowercase(w) == lowercase(value))) return;
    throw UsageError(fmt::format("{}: expected {}, found '{}'{}", flag, word_list(words), value,
                                 did_you_mean(nearest(value, words))));
  }
  const ValueKind kind = value_kind(opt);
  bool ok = true;
  if (kind == ValueKind::kInteger || kind == ValueKind::kUnsigned) {
    std::string_view v = value;
    if (v.size() > 1 && v[0] == '+') v.remove_prefix(1);
    int64_t i = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), i);
    ok = !v.empty() && ec == std::errc() && end == v.data() + v.size() &&
         (kind == ValueKind::kInteger || i >= 0);
    if (ec == std::errc::result_out_of_range)
      throw UsageError(fmt::format("{}: the number '{}' is out of range", flag, value));
  } else if (kind == ValueKind::kNumber) {
    char* end = nullptr;
    std::strtod(value.c_str(), &end);
    ok = !value.empty() && end == value.c_str() + value.size();
  }
  if (!ok) throw UsageError(fmt::format("{}: expected {}, found '{}'", flag, what_is_expected(opt), value));
}

}  // namespace

std::vector<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string_view bare = word;
  while (!bare.empty() && bare[0] == '-') bare.remove_prefix(1);
  int best = std::min(2, static_cast<int>(bare.size()) - 1);
  std::vector<std::string> out;
  for (const std::string& c : candidates) {
    const int d = damerau_levenshtein(word, c);
    if (d < best) {
      best = d;
      out.clear();
    }
    if (d == best && d > 0 && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

std::string did_you_mean(const std::vector<std::string>& suggestions) {
  return suggestions.empty() ? "" : " (did you mean " + word_list(suggestions) + "?)";
}

CLI::Option* choices(CLI::Option* opt, std::vector<std::string> words, bool ignore_case) {
  std::string shown;
  for (const std::string& w : words) shown += (shown.empty() ? "" : "|") + w;
  opt->type_name(shown);
  choice_table()[opt] = Choices{std::move(words), ignore_case};
  return opt;
}

const std::vector<std::string>& choices_of(const CLI::Option* opt) {
  static const std::vector<std::string> kNone;
  const auto it = choice_table().find(opt);
  return it == choice_table().end() ? kNone : it->second.words;
}

ValueKind value_kind(const CLI::Option* opt) {
  const auto it = kind_table().find(opt);
  return it == kind_table().end() ? ValueKind::kText : it->second;
}

void prepare_options(CLI::App& app) {
  for (CLI::App* cmd : app.get_subcommands({})) {
    for (CLI::Option* o : cmd->get_options()) {
      if (o == cmd->get_help_ptr()) continue;
      ValueKind kind = ValueKind::kText;
      const std::string type = o->get_type_name();
      if (!takes_value(o))
        kind = ValueKind::kNone;  // a flag
      else if (type.rfind("UINT", 0) == 0)
        kind = ValueKind::kUnsigned;
      else if (type.rfind("INT", 0) == 0)
        kind = ValueKind::kInteger;
      else if (type.rfind("FLOAT", 0) == 0)
        kind = ValueKind::kNumber;
      std::string shown;
      if (!o->get_lnames().empty()) {
        const auto named = kValueNames.find(o->get_lnames()[0]);
        if (named != kValueNames.end()) shown = named->second;
      }
      if (o->get_positional()) shown = "FILE";
      if (shown == "FILE") kind = ValueKind::kFile;
      if (shown == "DIR") kind = ValueKind::kDirectory;
      kind_table()[o] = kind;
      if (kind == ValueKind::kNone || !choices_of(o).empty()) continue;
      if (shown.empty())
        shown = kind == ValueKind::kNumber ? "NUMBER" : kind == ValueKind::kText ? "VALUE" : "N";
      o->type_name(shown);
    }
  }
}

std::vector<const CLI::App*> visible_commands(const CLI::App& app) {
  return app.get_subcommands([](const CLI::App* c) { return !c->get_group().empty(); });
}

void check_arguments(const CLI::App& app, int argc, const char* const* argv, std::string& command) {
  command.clear();
  int i = 1;
  // Before the command: only raycast's own --help and --version.
  for (; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") return;
    if (!looks_like_option(arg)) break;
    const std::string name = arg.substr(0, arg.find('='));
    if (app.get_option_no_throw(name) == nullptr)
      throw UsageError(
          fmt::format("unknown option '{}'{}", name, did_you_mean(nearest(name, option_names(app)))));
    return;  // --help or --version: CLI11 answers
  }
  if (i == argc) return;  // CLI11 says a command is required
  const std::string word = argv[i];
  const CLI::App* cmd = nullptr;
  std::vector<std::string> names;
  for (const CLI::App* c : visible_commands(app)) {
    names.push_back(c->get_name());
    if (c->get_name() == word) cmd = c;
  }
  if (cmd == nullptr)
    throw UsageError(fmt::format("unknown command '{}'{}; the commands are {}", word,
                                 did_you_mean(nearest(word, names)), word_list(names)));
  command = cmd->get_name();
  for (++i; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") return;  // the rest are positional
    if (!looks_like_option(arg)) continue;
    std::string name, value;
    bool has_value = false;
    if (arg.rfind("--", 0) == 0) {
      const size_t eq = arg.find('=');
      name = arg.substr(0, eq);
      has_value = eq != std::string::npos;
      if (has_value) value = arg.substr(eq + 1);
    } else {
      // -oFILE or -o FILE; several short flags together are not used here.
      name = arg.substr(0, 2);
      has_value = arg.size() > 2;
      if (has_value) value = arg.substr(arg[2] == '=' ? 3 : 2);
    }
    const CLI::Option* opt = cmd->get_option_no_throw(name);
    if (opt == nullptr)
      throw UsageError(
          fmt::format("unknown option '{}'{}", name, did_you_mean(nearest(name, option_names(*cmd)))));
    if (opt == cmd->get_help_ptr()) return;  // --help answers whatever follows
    if (!takes_value(opt)) continue;         // a flag (CLI11 checks a flag's =value)
    if (!has_value) {
      if (i + 1 == argc || looks_like_option(argv[i + 1]))
        throw UsageError(
            fmt::format("{}: missing its value ({}){}", name, what_is_expected(opt),
                        i + 1 == argc ? "" : fmt::format(", found the option '{}'", argv[i + 1])));
      value = argv[++i];
    } else if (value.empty()) {
      throw UsageError(fmt::format("{}: missing its value ({}) after '='", name, what_is_expected(opt)));
    }
    check_value(opt, name, value);
  }
}

std::string describe_parse_error(const CLI::App& app, const std::string& command, const CLI::ParseError& e) {
  std::string msg = e.what();
  const std::string prefix = command.empty() ? "" : command + ": ";
  const std::string extra = "argument was not expected: ", extras = "arguments were not expected: ";
  if (const size_t at = msg.find(extra); at != std::string::npos)
    return prefix + fmt::format("unexpected argument '{}'", msg.substr(at + extra.size()));
  if (const size_t at = msg.find(extras); at != std::string::npos)
    return prefix + fmt::format("unexpected arguments '{}'", msg.substr(at + extras.size()));
  if (msg == "A subcommand is required") {
    std::vector<std::string> names;
    for (const CLI::App* c : visible_commands(app)) names.push_back(c->get_name());
    return fmt::format("a command is required: {} (raycast --help says more)", word_list(names));
  }
  const std::string required = " is required";
  if (msg.size() > required.size() &&
      msg.compare(msg.size() - required.size(), required.size(), required) == 0) {
    std::string name = msg.substr(0, msg.size() - required.size());
    if (!name.empty() && name[0] != '-') {
      for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      return prefix + fmt::format("missing the {} argument (raycast {} --help)", name, command);
    }
    return prefix + msg;
  }
  if (!msg.empty()) msg[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(msg[0])));
  return prefix + msg;
}

}  // namespace raycast::cli
