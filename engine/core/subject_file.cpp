// Subject file loader. Strict for the same reason as the device config: a
// typo that silently fell back to a default would be a subject nobody measured.
#include "core/subject_file.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"
#include "core/strict_json.hpp"
#include "core/text.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

namespace bws {
namespace {

using nlohmann::json;

const char* const kKeys[] = {"format", "pseudonym", "height_m", "leg_length_m", "mass_kg", "paretic_side", "lovett"};
const char* const kRoman[] = {"I", "II", "III", "IV", "V"};

using strict_json::number_text;
std::string json_text(const json& v) { return strict_json::value_text(v); }

bool valid_pseudonym(const std::string& p) {
  if (p.empty() || p.size() > 32) return false;
  for (char c : p)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

class Reader {
 public:
  Reader(const json& root, const std::string& file) : root_(root), file_(file) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  std::string str(const char* key) const {
    const json& v = root_.at(key);
    if (!v.is_string()) fail(std::string(key) + " must be a string, got " + json_text(v));
    return v.get<std::string>();
  }

  double number_within(const char* key, double lo, double hi) const {
    const json& v = root_.at(key);
    if (!v.is_number()) fail(std::string(key) + " must be a number, got " + json_text(v));
    const double x = v.get<double>();
    // Written as !(inside) so that NaN (not representable in JSON, but cheap to be sure) fails too.
    if (!(x >= lo && x <= hi))
      fail(std::string(key) + " (" + number_text(x) + ") must lie within [" + number_text(lo) + ", " + number_text(hi) + "]");
    return x;
  }

 private:
  const json& root_;
  std::string file_;
};

// The body's three numbers, each named when it is out of range.
std::tuple<double, double, double> read_body(const Reader& read) {
  const double height_m = read.number_within("height_m", 1.2, 2.2);
  const double leg_length_m = read.number_within("leg_length_m", 0.4, 1.3);
  if (!(leg_length_m < height_m))
    read.fail("leg_length_m (" + number_text(leg_length_m) + ") must be below height_m (" + number_text(height_m) + ")");
  return {height_m, leg_length_m, read.number_within("mass_kg", 30, 200)};
}

}  // namespace

const char* lovett_roman(int grade) { return grade >= 1 && grade <= 5 ? kRoman[grade - 1] : "?"; }

void check_body(double height_m, double leg_length_m, double mass_kg, const std::string& where) {
  const json body = {{"height_m", height_m}, {"leg_length_m", leg_length_m}, {"mass_kg", mass_kg}};
  read_body(Reader(body, where));
}

SubjectFile parse_subject_file(const std::string& text, const std::string& file) {
  // Duplicate keys are refused: nlohmann would keep the second of two heights.
  const json root = strict_json::parse(text, file);
  if (!root.is_object()) throw Error(file + ": a subject file is a JSON object, got " + json_text(root));
  for (const auto& item : root.items()) {
    bool known = false;
    for (const char* k : kKeys) known = known || item.key() == k;
    if (!known)
      throw Error(file + ": unknown key " + item.key() +
                  " (allowed: format, pseudonym, height_m, leg_length_m, mass_kg, paretic_side, lovett)");
  }
  for (const char* k : kKeys)
    if (std::string(k) != "lovett" && !root.contains(k)) throw Error(file + ": missing key " + k);

  const Reader read(root, file);
  if (read.str("format") != kSubjectFormat)
    read.fail("format must be \"" + std::string(kSubjectFormat) + "\", got \"" + read.str("format") + "\"");
  SubjectFile s;
  s.source = file;
  s.pseudonym = read.str("pseudonym");
  if (!valid_pseudonym(s.pseudonym))
    read.fail("pseudonym must match ^[A-Za-z0-9_-]{1,32}$ (no names of people), got \"" + excerpt(s.pseudonym) + "\"");
  std::tie(s.height_m, s.leg_length_m, s.mass_kg) = read_body(read);

  const std::string side = read.str("paretic_side");
  if (side == "right") s.paretic_side = Side::Right;
  else if (side == "left") s.paretic_side = Side::Left;
  else if (side != "none") read.fail("paretic_side must be \"right\", \"left\" or \"none\", got \"" + side + "\"");

  const bool has_lovett = root.contains("lovett") && !root.at("lovett").is_null();
  if (!s.paretic_side) {
    if (has_lovett)
      read.fail("lovett must be absent or null when paretic_side is \"none\", got " + json_text(root.at("lovett")));
    return s;
  }
  if (!has_lovett) read.fail("lovett is required when paretic_side is \"" + side + "\" (\"I\" .. \"V\")");
  const json& v = root.at("lovett");
  for (int g = 1; g <= 5; ++g)
    if (v.is_string() && v.get<std::string>() == kRoman[g - 1]) s.lovett = g;
  if (s.lovett == 0) read.fail("lovett must be one of \"I\", \"II\", \"III\", \"IV\", \"V\", got " + json_text(v));
  return s;
}

SubjectFile load_subject_file(const std::string& path) {
  require_regular_file(path, path + ": subject file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open subject file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_subject_file(text.str(), path);
}

}  // namespace bws
