// The command line's manners, in one place for every subcommand: usage
// errors that name the flag and the value (with the nearest valid flag when
// one is close), choices shown as words in --help, and the option tables
// read back for the man pages and the shell completions (cli_docs.cpp).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace raycast::cli {

/// The candidates nearest to `word` when they are within distance 2 and
/// closer than the word is long (so "-x" does not suggest "-o"); empty when
/// none is. Several when they tie, in the candidates' order.
std::vector<std::string> nearest(std::string_view word, const std::vector<std::string>& candidates);

/// " (did you mean --fov?)" for the suggestions, "" for none.
std::string did_you_mean(const std::vector<std::string>& suggestions);

/// Declares an option's values: --help shows `--aa none|grid|jitter|adaptive`,
/// the completions offer the words, and any other value is a usage error
/// naming the flag, the value and the choices. Returns `opt`.
CLI::Option* choices(CLI::Option* opt, std::vector<std::string> words, bool ignore_case = false);

/// The words of an option declared with choices() (empty for others).
const std::vector<std::string>& choices_of(const CLI::Option* opt);

/// False for a flag (--json), true for an option that takes a value.
inline bool takes_value(const CLI::Option* opt) { return opt->get_expected_max() > 0; }

/// What an option's value is, for checking it and for the completions.
enum class ValueKind { kNone, kInteger, kUnsigned, kNumber, kFile, kDirectory, kText };
ValueKind value_kind(const CLI::Option* opt);

/// After every command is registered: shows value types in words (FILE, N,
/// NUMBER, WIDTHxHEIGHT, ...) instead of CLI11's TEXT/INT/FLOAT, and
/// remembers each option's kind of value for check_arguments().
void prepare_options(CLI::App& app);

/// Checks the command line before CLI11 parses it, so that the first
/// mistake is named whatever CLI11 would have complained about first: an
/// unknown command or option (with the nearest valid one), an option's
/// missing value, a value that is not a number or not one of the choices.
/// Sets `command` to the subcommand's name ("" when there is none yet) and
/// throws UsageError with the message (without the "SUBCOMMAND: " prefix).
void check_arguments(const CLI::App& app, int argc, const char* const* argv, std::string& command);

/// CLI11's own error, in the same words as check_arguments'.
std::string describe_parse_error(const CLI::App& app, const std::string& command, const CLI::ParseError& e);

/// The subcommands a user can choose (without hidden ones), in order.
std::vector<const CLI::App*> visible_commands(const CLI::App& app);

/// The man pages: raycast.1 and raycast-COMMAND.1 for each command, in `dir`
/// (cli_docs.cpp). Throws raycast::Error when a file cannot be written.
void write_man_pages(const CLI::App& app, const std::string& dir, const std::string& version);
/// bash-completion/completions/raycast and zsh/site-functions/_raycast under `dir`.
void write_completions(const CLI::App& app, const std::string& dir);

}  // namespace raycast::cli
