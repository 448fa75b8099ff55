#pragma once
// Command-line parsing shared by every `bws` subcommand: each declares its
// options once (name, value name, help text, default), and gets --help,
// unknown-option and bad-value errors in one consistent shape:
//   bws simulate: --speed expects a number, got 'fast'

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace bws::app {

struct OptionSpec {
  std::string name;         // without the leading "--"
  std::string value;        // value name shown in --help, e.g. "M/S"; empty for a flag
  std::string help;
  std::string default_value;  // shown in --help; empty = no default
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // Throws UsageError for unknown options, missing values or wrong positional counts.
  Args(std::string command, std::string summary, std::vector<OptionSpec> specs,
       std::vector<std::string> positional_names, const std::vector<std::string>& argv);

  bool help_requested() const { return help_; }
  // Prints the help to stdout when --help was given; callers then return 0.
  bool print_help_if_requested() const;
  std::string help_text() const;

  bool flag(const std::string& name) const;
  bool has(const std::string& name) const;
  std::string str(const std::string& name) const;  // value or the spec's default
  double number(const std::string& name) const;    // finite double or UsageError
  double number_in(const std::string& name, double lo, double hi) const;
  long integer(const std::string& name) const;
  const std::string& positional(size_t i) const { return positional_.at(i); }
  const std::string& command() const { return command_; }

 private:
  const OptionSpec& spec(const std::string& name) const;
  std::string command_, summary_;
  std::vector<OptionSpec> specs_;
  std::vector<std::string> positional_names_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

// How many arguments are positional, for a command whose positional count
// varies (SESSION...): Args takes a fixed number of positional names, so they
// are sized to this. An argument starting with "-" is an option; the one
// after "--NAME" is its value when NAME is in value_options.
size_t count_positionals(const std::vector<std::string>& argv, const std::vector<std::string>& value_options = {});

// Prints rows as columns padded to the widest cell (+2 spaces), one line per
// row; widths count bytes, so a multi-byte sign ("±") must appear in every row
// of its column to keep them aligned.
void print_table(const std::vector<std::vector<std::string>>& rows);

}  // namespace bws::app
