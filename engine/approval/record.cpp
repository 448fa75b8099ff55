#include "approval/record.hpp"

#include "approval/crypto.hpp"
#include "approval/lua_requires.hpp"
#include "core/error.hpp"

#include <nlohmann/json.hpp>

#include <ctime>
#include <set>

namespace bws::approval {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

void check_path(const std::string& what, const std::string& path) {
  if (path.empty()) throw Error(what + " path is empty");
  for (unsigned char c : path)
    if (c <= ' ' || c == 0x7F)
      throw Error(what + " path '" + path + "' contains whitespace or a control character, which the canonical form cannot hold");
}

void check_sha(const std::string& what, const std::string& sha) {
  bool ok = sha.size() == 64;
  for (char c : sha) ok = ok && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
  if (!ok) throw Error(what + " sha256 '" + sha + "' must be 64 lower-case hex digits");
}

void check_pinned(const std::string& what, const PinnedFile& f) {
  check_path(what, f.path);
  check_sha(what, f.sha256);
}

// nlohmann keeps the last of two equal keys; in a signed record a duplicate is
// refused rather than silently resolved.
class DuplicateKeyGuard {
 public:
  explicit DuplicateKeyGuard(const std::string& file) : file_(file) {}
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys_.emplace_back();
    if (event == json::parse_event_t::object_end) keys_.pop_back();
    if (event == json::parse_event_t::key && !keys_.back().insert(parsed.get<std::string>()).second)
      throw Error(file_ + ": malformed approval record: duplicate key " + parsed.get<std::string>());
    return true;
  }

 private:
  std::string file_;
  std::vector<std::set<std::string>> keys_;
};

class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": malformed approval record: " + what); }

  void keys(const json& object, const std::string& where, const std::set<std::string>& required,
            const std::set<std::string>& optional = {}) const {
    if (!object.is_object()) fail(where + " must be an object, got " + std::string(object.type_name()));
    for (const auto& item : object.items())
      if (!required.count(item.key()) && !optional.count(item.key())) fail("unknown key " + prefixed(where, item.key()));
    for (const auto& k : required)
      if (!object.contains(k)) fail("missing key " + prefixed(where, k));
  }

  std::string str(const json& object, const std::string& where, const std::string& key) const {
    const json& v = object.at(key);
    if (!v.is_string()) fail(prefixed(where, key) + " must be a string, got " + std::string(v.type_name()));
    return v.get<std::string>();
  }

  PinnedFile pinned(const json& object, const std::string& where) const {
    keys(object, where, {"path", "sha256"});
    return {str(object, where, "path"), str(object, where, "sha256")};
  }

 private:
  static std::string prefixed(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }
  std::string file_;
};

ordered_json pinned_json(const PinnedFile& f) { return ordered_json{{"path", f.path}, {"sha256", f.sha256}}; }

}  // namespace

bool valid_utc_date(const std::string& d) {
  static const char kShape[] = "dddd-dd-ddTdd:dd:ddZ";
  if (d.size() != sizeof kShape - 1) return false;
  for (size_t i = 0; i < d.size(); ++i)
    if (kShape[i] == 'd' ? !(d[i] >= '0' && d[i] <= '9') : d[i] != kShape[i]) return false;
  const auto num = [&](size_t at, size_t n) { return std::stoi(d.substr(at, n)); };
  return num(5, 2) >= 1 && num(5, 2) <= 12 && num(8, 2) >= 1 && num(8, 2) <= 31 && num(11, 2) <= 23 &&
         num(14, 2) <= 59 && num(17, 2) <= 60;  // 60: a leap second
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void check_fields(const ApprovalRecord& r) {
  check_pinned("protocol", r.protocol);
  std::string previous;
  for (const ModuleEntry& m : r.modules) {
    if (!valid_module_name(m.name)) throw Error("module name '" + m.name + "' must be dotted identifiers ([A-Za-z0-9_]+ joined by '.')");
    if (!previous.empty() && !(previous < m.name)) throw Error("modules must be sorted by name without repeats ('" + m.name + "' after '" + previous + "')");
    previous = m.name;
    check_pinned("module " + m.name, {m.path, m.sha256});
  }
  if (r.model) check_pinned("model", *r.model);
  if (r.device_config) check_pinned("device_config", *r.device_config);
  if (!valid_key_name(r.signer)) throw Error("signer '" + r.signer + "' must match [A-Za-z0-9_-]{1,64}");
  if (!valid_utc_date(r.date_utc)) throw Error("date_utc '" + r.date_utc + "' must be UTC ISO 8601, YYYY-MM-DDTHH:MM:SSZ");
}

std::string canonical_string(const ApprovalRecord& r) {
  check_fields(r);
  std::string s = std::string(kRecordFormat) + "\n";
  s += "protocol " + r.protocol.path + " " + r.protocol.sha256 + "\n";
  for (const ModuleEntry& m : r.modules) s += "module " + m.name + " " + m.path + " " + m.sha256 + "\n";
  if (r.model) s += "model " + r.model->path + " " + r.model->sha256 + "\n";
  if (r.device_config) s += "device_config " + r.device_config->path + " " + r.device_config->sha256 + "\n";
  s += "signer " + r.signer + "\n";
  s += "date " + r.date_utc + "\n";
  return s;
}

std::string record_json(const ApprovalRecord& r) {
  ordered_json j;
  j["format"] = kRecordFormat;
  j["protocol"] = pinned_json(r.protocol);
  j["modules"] = ordered_json::array();
  for (const ModuleEntry& m : r.modules)
    j["modules"].push_back(ordered_json{{"name", m.name}, {"path", m.path}, {"sha256", m.sha256}});
  if (r.model) j["model"] = pinned_json(*r.model);
  if (r.device_config) j["device_config"] = pinned_json(*r.device_config);
  j["signer"] = r.signer;
  j["date_utc"] = r.date_utc;
  j["signature"] = r.signature;
  return j.dump(2) + "\n";
}

ApprovalRecord parse_record(const std::string& text, const std::string& file) {
  json root;
  try {
    root = json::parse(text, DuplicateKeyGuard(file));
  } catch (const json::parse_error& e) {
    // e.what() carries nlohmann's "line L, column C".
    throw Error(file + ": malformed approval record: " + e.what());
  } catch (const json::exception& e) {
    throw Error(file + ": malformed approval record: " + e.what());
  }
  const Reader read(file);
  read.keys(root, "", {"format", "protocol", "modules", "signer", "date_utc", "signature"}, {"model", "device_config"});
  if (read.str(root, "", "format") != kRecordFormat)
    read.fail("format must be \"" + std::string(kRecordFormat) + "\", got \"" + read.str(root, "", "format") + "\"");
  ApprovalRecord r;
  r.protocol = read.pinned(root.at("protocol"), "protocol");
  const json& modules = root.at("modules");
  if (!modules.is_array()) read.fail("modules must be an array, got " + std::string(modules.type_name()));
  for (size_t i = 0; i < modules.size(); ++i) {
    const std::string where = "modules[" + std::to_string(i) + "]";
    read.keys(modules[i], where, {"name", "path", "sha256"});
    r.modules.push_back({read.str(modules[i], where, "name"), read.str(modules[i], where, "path"),
                         read.str(modules[i], where, "sha256")});
  }
  if (root.contains("model")) r.model = read.pinned(root.at("model"), "model");
  if (root.contains("device_config")) r.device_config = read.pinned(root.at("device_config"), "device_config");
  r.signer = read.str(root, "", "signer");
  r.date_utc = read.str(root, "", "date_utc");
  r.signature = read.str(root, "", "signature");
  try {
    check_fields(r);
  } catch (const Error& e) {
    read.fail(e.what());
  }
  return r;
}

}  // namespace bws::approval
