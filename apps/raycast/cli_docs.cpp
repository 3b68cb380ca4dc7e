// Man pages (roff) and bash/zsh completions, written from the same CLI11
// option tables as --help: `raycast --man-pages DIR` and
// `raycast --completions DIR` (run by the build; see CMakeLists.txt).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "cli.hpp"
#include "cli_errors.hpp"
#include "raycast/error.hpp"

namespace raycast::cli {

namespace {

// The files each command's positional argument reads, for the completions
// (extensions, any case).
const std::map<std::string, std::string> kInputTypes = {
    {"render", "csg|scad|nff"},      {"edges", "csg|scad|nff"},
    {"mass", "csg|scad|nff"},        {"query", "csg|scad|nff"},
    {"info", "csg|scad|nff"},        {"view", "csg|scad|nff"},
    {"bench", "csg|scad|nff"},       {"maze", "txt|map|tmj"},
    {"terrain", "png|tif|tiff|hgt"}, {"volume", "nii|gz|nrrd|nhdr|mha|mhd|raw"},
};

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw Error(FileLoc{path.string(), 0, 0}, "cannot write file");
}

// Text for roff: backslashes escaped, and a line that would start with a
// control character ('.' or ''') made safe.
std::string roff(const std::string& s) {
  std::string out;
  bool line_start = true;
  for (char c : s) {
    if (line_start && (c == '.' || c == '\'')) out += "\\&";
    if (c == '\\')
      out += "\\e";
    else
      out += c;
    line_start = c == '\n';
  }
  return out;
}
// An option or command name in roff: hyphens as minus signs (so that they
// can be searched and copied).
std::string roff_name(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '-' ? std::string("\\-") : std::string(1, c);
  return out;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::vector<const CLI::Option*> options_of(const CLI::App& cmd) {
  return cmd.get_options([](const CLI::Option* o) { return o->nonpositional(); });
}
std::vector<const CLI::Option*> positionals_of(const CLI::App& cmd) {
  return cmd.get_options([](const CLI::Option* o) { return o->get_positional(); });
}

std::string names_of(const CLI::Option* o, const std::string& separator) {
  std::string out;
  for (const std::string& n : o->get_snames()) out += (out.empty() ? "" : separator) + "-" + n;
  for (const std::string& n : o->get_lnames()) out += (out.empty() ? "" : separator) + "--" + n;
  return out;
}

const char* kExitStatus =
    ".SH EXIT STATUS\n"
    ".TP\n.B 0\nSuccess.\n"
    ".TP\n.B 1\nAn input error: the message names the file, line and column (or JSON path).\n"
    ".TP\n.B 2\nA usage error: the message names the command, the option and the value.\n"
    ".TP\n.B 128+N\nInterrupted by signal N; no partial output is left.\n";

std::string man_page(const CLI::App& cmd, const std::string& version) {
  const std::string name = "raycast-" + cmd.get_name();
  std::string out = fmt::format(".TH {} 1 \"\" \"{}\" \"User Commands\"\n", upper(name), version);
  out += fmt::format(".SH NAME\n{} \\- {}\n", roff_name(name), roff(cmd.get_description()));
  out += fmt::format(".SH SYNOPSIS\n.B raycast {}\n[\\fIOPTIONS\\fR]", roff_name(cmd.get_name()));
  for (const CLI::Option* p : positionals_of(cmd))
    out += p->get_required() ? fmt::format(" \\fI{}\\fR", upper(p->get_name()))
                             : fmt::format(" [\\fI{}\\fR]", upper(p->get_name()));
  out += "\n.SH DESCRIPTION\n" + roff(cmd.get_description()) + ".\n";
  if (!positionals_of(cmd).empty()) {
    out += ".SH ARGUMENTS\n";
    for (const CLI::Option* p : positionals_of(cmd))
      out += fmt::format(".TP\n.I {}\n{}\n", upper(p->get_name()), roff(p->get_description()));
  }
  out += ".SH OPTIONS\n";
  for (const CLI::Option* o : options_of(cmd)) {
    std::string head;
    for (const std::string& n : o->get_snames())
      head += (head.empty() ? "" : ", ") + ("\\fB\\-" + n + "\\fR");
    for (const std::string& n : o->get_lnames())
      head += (head.empty() ? "" : ", ") + ("\\fB" + roff_name("--" + n) + "\\fR");
    if (takes_value(o)) head += " \\fI" + roff(o->get_type_name()) + "\\fR";
    out += fmt::format(".TP\n{}\n{}\n", head, roff(o->get_description()));
  }
  out += kExitStatus;
  out += fmt::format(".SH SEE ALSO\n.BR raycast (1)\n");
  return out;
}

std::string main_page(const CLI::App& app, const std::string& version) {
  std::string out = fmt::format(".TH RAYCAST 1 \"\" \"{}\" \"User Commands\"\n", version);
  out += fmt::format(".SH NAME\nraycast \\- {}\n",
                     roff(app.get_description().substr(app.get_description().find(": ") + 2)));
  out +=
      ".SH SYNOPSIS\n.B raycast\n\\fICOMMAND\\fR [\\fIOPTIONS\\fR] [\\fIFILE\\fR]\n.br\n"
      ".B raycast\n\\fICOMMAND\\fR \\fB\\-\\-help\\fR\n.br\n.B raycast \\-\\-version\n";
  out += ".SH DESCRIPTION\n" + roff(app.get_description()) +
         ".\nEach command has its own page, named in SEE ALSO, and its own \\fB\\-\\-help\\fR.\n";
  out += ".SH COMMANDS\n";
  for (const CLI::App* c : visible_commands(app))
    out += fmt::format(".TP\n.B {}\n{} (\\fBraycast\\-{}\\fR(1))\n", roff_name(c->get_name()),
                       roff(c->get_description()), roff_name(c->get_name()));
  out +=
      ".SH OPTIONS\n.TP\n\\fB\\-h\\fR, \\fB\\-\\-help\\fR\nPrint the commands and exit.\n"
      ".TP\n\\fB\\-\\-version\\fR\nPrint the version and exit.\n";
  out += kExitStatus;
  out += ".SH SEE ALSO\n";
  const std::vector<const CLI::App*> commands = visible_commands(app);
  for (size_t i = 0; i < commands.size(); ++i)
    out += fmt::format(".BR raycast\\-{} (1){}\n", roff_name(commands[i]->get_name()),
                       i + 1 < commands.size() ? "," : "");
  return out;
}

// A word for a shell's single-quoted string.
std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string bash_completion(const CLI::App& app) {
  std::string commands;
  for (const CLI::App* c : visible_commands(app)) commands += (commands.empty() ? "" : " ") + c->get_name();
  std::string out =
      "# bash completion for raycast: commands, options, their choices and file types.\n"
      "# Generated by `raycast --completions` from the option tables --help prints.\n"
      "_raycast() {\n"
      "  local cur prev words cword split\n"
      "  _init_completion -s || return\n"
      "  local cmd='' i\n"
      "  for ((i = 1; i < cword; i++)); do\n"
      "    if [[ ${words[i]} != -* ]]; then cmd=${words[i]}; break; fi\n"
      "  done\n"
      "  if [[ -z $cmd ]]; then\n"
      "    if [[ $cur == -* ]]; then\n"
      "      COMPREPLY=($(compgen -W '--help --version' -- \"$cur\"))\n"
      "    else\n"
      "      COMPREPLY=($(compgen -W '" +
      commands +
      "' -- \"$cur\"))\n"
      "    fi\n"
      "    return\n"
      "  fi\n"
      "  case $cmd in\n";
  for (const CLI::App* c : visible_commands(app)) {
    std::string flags, files, dirs, values;
    std::string by_choice;
    for (const CLI::Option* o : options_of(*c)) {
      flags += (flags.empty() ? "" : " ") + names_of(o, " ");
      if (!takes_value(o)) continue;
      const std::string names = names_of(o, "|");
      const std::vector<std::string>& words = choices_of(o);
      if (!words.empty()) {
        std::string list;
        for (const std::string& w : words) list += (list.empty() ? "" : " ") + w;
        by_choice += fmt::format("        {}) COMPREPLY=($(compgen -W {} -- \"$cur\")); return ;;\n", names,
                                 sh_quote(list));
      } else if (value_kind(o) == ValueKind::kFile) {
        files += (files.empty() ? "" : "|") + names;
      } else if (value_kind(o) == ValueKind::kDirectory) {
        dirs += (dirs.empty() ? "" : "|") + names;
      } else {
        values += (values.empty() ? "" : "|") + names;
      }
    }
    out += "    " + c->get_name() + ")\n      case $prev in\n" + by_choice;
    if (!files.empty()) out += "        " + files + ") _filedir; return ;;\n";
    if (!dirs.empty()) out += "        " + dirs + ") _filedir -d; return ;;\n";
    if (!values.empty())
      out += "        " + values + ") return ;;  # a number or a shape: nothing to offer\n";
    out += "      esac\n";
    out += "      if [[ $cur == -* ]]; then COMPREPLY=($(compgen -W " + sh_quote(flags) +
           " -- \"$cur\")); return; fi\n";
    const auto types = kInputTypes.find(c->get_name());
    out +=
        types == kInputTypes.end() ? "      _filedir\n" : "      _filedir " + sh_quote(types->second) + "\n";
    out += "      ;;\n";
  }
  out += "  esac\n}\ncomplete -F _raycast raycast\n";
  return out;
}

// Text inside an _arguments spec's [description]: its brackets and colons escaped.
std::string zsh_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '[' || c == ']' || c == ':' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string zsh_completion(const CLI::App& app) {
  std::string out =
      "#compdef raycast\n"
      "# zsh completion for raycast: commands, options, their choices and file types.\n"
      "# Generated by `raycast --completions` from the option tables --help prints.\n"
      "_raycast() {\n"
      "  local -a commands\n"
      "  commands=(\n";
  for (const CLI::App* c : visible_commands(app))
    out += "    " + sh_quote(c->get_name() + ":" + zsh_text(c->get_description())) + "\n";
  out +=
      "  )\n"
      "  if (( CURRENT == 2 )); then\n"
      "    _describe -t commands 'raycast command' commands\n"
      "    return\n"
      "  fi\n"
      "  local cmd=$words[2]\n"
      "  shift words\n"
      "  (( CURRENT-- ))\n"
      "  case $cmd in\n";
  for (const CLI::App* c : visible_commands(app)) {
    out += "    " + c->get_name() + ")\n      _arguments -s \\\n";
    for (const CLI::Option* o : options_of(*c)) {
      std::string action;
      if (takes_value(o)) {
        const std::vector<std::string>& words = choices_of(o);
        if (!words.empty()) {
          std::string list;
          for (const std::string& w : words) list += (list.empty() ? "" : " ") + w;
          action = ":value:(" + list + ")";
        } else if (value_kind(o) == ValueKind::kFile) {
          action = ":file:_files";
        } else if (value_kind(o) == ValueKind::kDirectory) {
          action = ":folder:_files -/";
        } else {
          action = ":" + zsh_text(o->get_type_name()) + ": ";
        }
      }
      const bool repeat = o->get_lnames().size() == 1 && o->get_lnames()[0] == "define";
      const std::string desc = "[" + zsh_text(o->get_description()) + "]" + action;
      const std::vector<std::string> names = [&] {
        std::vector<std::string> n;
        for (const std::string& s : o->get_snames()) n.push_back("-" + s);
        for (const std::string& s : o->get_lnames()) n.push_back("--" + s);
        return n;
      }();
      for (const std::string& n : names) {
        const std::string eq = takes_value(o) && n.rfind("--", 0) == 0 ? "=" : "";
        std::string spec = repeat ? "*" : "";
        spec += n;
        spec += eq;
        spec += desc;
        out += "        " + sh_quote(spec) + " \\\n";
      }
    }
    const auto types = kInputTypes.find(c->get_name());
    const std::string glob = types == kInputTypes.end() ? "" : " -g \"*.(" + types->second + ")(-.)\"";
    for (const CLI::Option* p : positionals_of(*c))
      out += "        " + sh_quote("1:" + p->get_name() + ":_files" + glob) + " \\\n";
    out += "        && return\n      ;;\n";
  }
  out += "  esac\n}\n_raycast \"$@\"\n";
  return out;
}

}  // namespace

void write_man_pages(const CLI::App& app, const std::string& dir, const std::string& version) {
  write_file(std::filesystem::path(dir) / "raycast.1", main_page(app, version));
  for (const CLI::App* c : visible_commands(app))
    write_file(std::filesystem::path(dir) / ("raycast-" + c->get_name() + ".1"), man_page(*c, version));
}

void write_completions(const CLI::App& app, const std::string& dir) {
  write_file(std::filesystem::path(dir) / "bash-completion/completions/raycast", bash_completion(app));
  write_file(std::filesystem::path(dir) / "zsh/site-functions/_raycast", zsh_completion(app));
}

}  // namespace raycast::cli
