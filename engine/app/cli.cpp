#include "app/cli.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace bws::app {

Args::Args(std::string command, std::string summary, std::vector<OptionSpec> specs,
           std::vector<std::string> positional_names, const std::vector<std::string>& argv)
    : command_(std::move(command)),
      summary_(std::move(summary)),
      specs_(std::move(specs)),
      positional_names_(std::move(positional_names)) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      return;
    }
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2), value;
      const auto eq = name.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const OptionSpec& s = spec(name);
      if (s.value.empty()) {
        if (inline_value) throw UsageError(command_ + ": --" + name + " takes no value");
        value = "1";
      } else if (!inline_value) {
        if (i + 1 >= argv.size()) throw UsageError(command_ + ": --" + name + " needs a value (" + s.value + ")");
        value = argv[++i];
      }
      values_[name] = value;
    } else {
      positional_.push_back(a);
    }
  }
  if (positional_.size() != positional_names_.size()) {
    if (positional_.size() < positional_names_.size())
      throw UsageError(command_ + ": missing " + positional_names_[positional_.size()] + " (see --help)");
    throw UsageError(command_ + ": unexpected argument '" + positional_[positional_names_.size()] + "'");
  }
}

const OptionSpec& Args::spec(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return s;
  throw UsageError(command_ + ": unknown option --" + name + " (see --help)");
}

std::string Args::help_text() const {
  std::ostringstream o;
  o << "usage: bws " << command_;
  for (const auto& p : positional_names_) o << ' ' << p;
  if (!specs_.empty()) o << " [options]";
  o << "\n\n" << summary_ << "\n";
  if (!specs_.empty()) o << "\noptions:\n";
  for (const auto& s : specs_) {
    std::string left = "  --" + s.name + (s.value.empty() ? "" : " " + s.value);
    if (left.size() < 30) left.resize(30, ' ');
    else left += "  ";
    o << left << s.help;
    if (!s.default_value.empty()) o << " (default " << s.default_value << ")";
    o << "\n";
  }
  o << "  --help                      show this help\n";
  return o.str();
}

bool Args::print_help_if_requested() const {
  if (help_) std::fputs(help_text().c_str(), stdout);
  return help_;
}

bool Args::flag(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

bool Args::has(const std::string& name) const {
  spec(name);
  return values_.count(name) > 0;
}

std::string Args::str(const std::string& name) const {
  const OptionSpec& s = spec(name);
  const auto it = values_.find(name);
  return it != values_.end() ? it->second : s.default_value;
}

double Args::number(const std::string& name) const {
  const std::string v = str(name);
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE || !std::isfinite(x))
    throw UsageError(command_ + ": --" + name + " expects a number, got '" + v + "'");
  return x;
}

double Args::number_in(const std::string& name, double lo, double hi) const {
  const double x = number(name);
  if (x < lo || x > hi) {
    std::ostringstream o;
    o << command_ << ": --" << name << " must be in [" << lo << ", " << hi << "], got " << str(name);
    throw UsageError(o.str());
  }
  return x;
}

long Args::integer(const std::string& name) const {
  const std::string v = str(name);
  errno = 0;
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || end != v.c_str() + v.size() || errno == ERANGE)
    throw UsageError(command_ + ": --" + name + " expects an integer, got '" + v + "'");
  return x;
}

size_t count_positionals(const std::vector<std::string>& argv, const std::vector<std::string>& value_options) {
  size_t n = 0;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.rfind("-", 0) != 0) {
      ++n;
      continue;
    }
    const std::string name = a.rfind("--", 0) == 0 ? a.substr(2) : std::string();
    if (!name.empty() && name.find('=') == std::string::npos &&
        std::find(value_options.begin(), value_options.end(), name) != value_options.end())
      ++i;  // its value
  }
  return n;
}

void print_table(const std::vector<std::vector<std::string>>& raw) {
  // Cells come from session folders and analysis files (labels, pseudonyms):
  // control characters in them are shown escaped.
  std::vector<std::vector<std::string>> rows = raw;
  for (auto& r : rows)
    for (auto& cell : r) cell = terminal_safe(cell);
  std::vector<size_t> width;
  for (const auto& r : rows)
    for (size_t i = 0; i < r.size(); ++i) {
      if (width.size() <= i) width.push_back(0);
      width[i] = std::max(width[i], r[i].size());
    }
  for (const auto& r : rows) {
    std::string line;
    for (size_t i = 0; i < r.size(); ++i) {
      line += r[i];
      if (i + 1 < r.size()) line += std::string(width[i] - r[i].size() + 2, ' ');
    }
    std::printf("%s\n", line.c_str());
  }
}

}  // namespace bws::app
