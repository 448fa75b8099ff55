// bws protocol: approval of protocol files for the clinic (docs/approval.md).
//   bws protocol approve FILE --key K [--signer NAME] [--model PATH] [--device PATH]
//   bws protocol verify FILE
//   bws protocol keygen NAME --out DIR
// verify exits with the VerifyStatus: 0 verified, 1 no record, 2 hash
// mismatch, 3 bad signature (one line says which file). Usage errors exit 2
// as everywhere in bws, so scripts should give verify well-formed arguments.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "approval/approval.hpp"
#include "approval/crypto.hpp"
#include "core/error.hpp"

#include <cstdio>
#include <filesystem>

namespace bws::app {
namespace {

namespace fs = std::filesystem;

// --key is a secret key file, or the name of one in <root>/protocols/keys/
// (real private keys stay outside the repository; the test key lives in tests/approval/keys/).
fs::path key_file(const std::string& key, const fs::path& root) {
  if (fs::is_regular_file(key) || !approval::valid_key_name(key)) return key;
  return root / "protocols" / "keys" / (key + ".key");
}

int approve(const std::vector<std::string>& argv) {
  const Args args("protocol approve",
                  "Signs FILE, every scripts/lib module it requires (transitively) and optionally the model\n"
                  "and device config it must run with, and writes protocols/approvals/<stem>.json.\n"
                  "The signer's public key must be protocols/keys/<signer>.pub.",
                  {
                      {"key", "PATH_OR_NAME", "secret key file (or NAME for protocols/keys/NAME.key) (required)", ""},
                      {"signer", "NAME", "key name in protocols/keys/ (default: the key file's stem)", ""},
                      {"model", "PATH", "pin this model file", ""},
                      {"device", "PATH", "pin this device config", ""},
                  },
                  {"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("key")) throw UsageError("protocol approve: --key PATH_OR_NAME is required");
  const fs::path protocol = args.positional(0);
  const fs::path root = approval::find_repo_root(protocol);
  approval::ApproveOptions o;
  o.secret_key = key_file(args.str("key"), root);
  o.signer = args.has("signer") ? args.str("signer") : o.secret_key.stem().string();
  if (args.has("model")) o.model = args.str("model");
  if (args.has("device")) o.device_config = args.str("device");
  o.date_utc = approval::utc_now();
  const approval::ApprovalRecord r = approval::approve(root, protocol, o);
  std::printf("%s: approved by %s on %s (%zu module%s%s%s)\n", r.protocol.path.c_str(), r.signer.c_str(),
              r.date_utc.c_str(), r.modules.size(), r.modules.size() == 1 ? "" : "s", r.model ? ", model pinned" : "",
              r.device_config ? ", device config pinned" : "");
  std::printf("%s\n", approval::record_path(root, protocol).lexically_normal().c_str());
  return 0;
}

int verify(const std::vector<std::string>& argv) {
  const Args args("protocol verify",
                  "Checks FILE against its approval record. Exit code: 0 verified, 1 no record,\n"
                  "2 hash mismatch (protocol, module, model or device config), 3 bad signature\n"
                  "(tampered or malformed record, signer not in protocols/keys/).",
                  {}, {"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  const fs::path protocol = args.positional(0);
  const approval::VerifyResult v = approval::verify(approval::find_repo_root(protocol), protocol);
  if (v.status == approval::VerifyStatus::Verified)
    std::printf("%s\n", v.message.c_str());
  else
    std::fprintf(stderr, "bws protocol verify: %s: %s\n", approval::status_name(v.status), v.message.c_str());
  return static_cast<int>(v.status);
}

int keygen(const std::vector<std::string>& argv) {
  const Args args("protocol keygen",
                  "Makes an Ed25519 key pair: DIR/NAME.key (secret, mode 0600; keep it outside the repository)\n"
                  "and DIR/NAME.pub (publish it in protocols/keys/ to let records signed by NAME verify).",
                  {{"out", "DIR", "where the two files go (required)", ""}}, {"NAME"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("protocol keygen: --out DIR is required");
  const std::string name = args.positional(0);
  if (!approval::valid_key_name(name))
    throw UsageError("protocol keygen: NAME must match [A-Za-z0-9_-]{1,64}, got '" + name + "'");
  const fs::path dir = args.str("out");
  approval::write_key_pair(dir, name, approval::generate_key_pair());
  std::printf("%s\n%s\n", (dir / (name + ".key")).lexically_normal().c_str(),
              (dir / (name + ".pub")).lexically_normal().c_str());
  return 0;
}

}  // namespace

int cmd_protocol(const std::vector<std::string>& argv) {
  static const char* kUsage =
      "usage: bws protocol approve FILE --key PATH_OR_NAME [--signer NAME] [--model PATH] [--device PATH]\n"
      "       bws protocol verify FILE\n"
      "       bws protocol keygen NAME --out DIR\n"
      "(each has --help; docs/approval.md)\n";
  if (argv.empty() || argv[0] == "--help" || argv[0] == "-h") {
    std::fputs(kUsage, argv.empty() ? stderr : stdout);
    return argv.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(argv.begin() + 1, argv.end());
  if (argv[0] == "approve") return approve(rest);
  if (argv[0] == "verify") return verify(rest);
  if (argv[0] == "keygen") return keygen(rest);
  throw UsageError("protocol: unknown subcommand '" + argv[0] + "' (approve, verify, keygen)");
}

}  // namespace bws::app
