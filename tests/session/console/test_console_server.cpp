// ConsoleServer: the owner-only socket, one client at a time, the line protocol.
#include "core/error.hpp"
#include "session/console/console_server.hpp"
#include "session/console/wire.hpp"
#include "session/console/test_client.hpp"
#include "support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

namespace bws::console {
namespace {

using Kind = ConsoleServer::Event::Kind;
using ::testing::HasSubstr;

unsigned mode_of(const std::string& path) {
  struct stat st{};
  EXPECT_EQ(lstat(path.c_str(), &st), 0) << path;
  return static_cast<unsigned>(st.st_mode & 07777);
}

std::vector<ConsoleServer::Event> poll(ConsoleServer& s) {
  std::vector<ConsoleServer::Event> e;
  s.poll(e);
  return e;
}

TEST(ConsoleWire, EscapeRoundTripsNewlinesAndBackslashes) {
  const std::string text = "for i = 1, 2 do\n  print('a\\\\b')\r\nend";
  const std::string e = escape(text);
  EXPECT_EQ(e.find('\n'), std::string::npos);
  EXPECT_EQ(unescape(e), text);
  EXPECT_EQ(escape("a\nb\\"), "a\\nb\\\\");
}

TEST(ConsoleServer, SocketIsOwnerOnlyInAnOwnerOnlyDirectory) {
  test::TempDir tmp("bws-console-perm");
  const std::string dir = (tmp.path() / "sock").string();  // missing: created 0700
  const std::string path = dir + "/console.sock";
  {
    ConsoleServer server(path);
    EXPECT_EQ(mode_of(dir), 0700u);
    EXPECT_EQ(mode_of(path), 0600u);
    struct stat st{};
    ASSERT_EQ(lstat(path.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
  }
  struct stat st{};
  EXPECT_NE(lstat(path.c_str(), &st), 0) << "the socket file is removed with the server";
}

TEST(ConsoleServer, RefusesADirectoryOthersCanEnter) {
  test::TempDir tmp("bws-console-open");
  const std::string dir = (tmp.path() / "open").string();
  ASSERT_EQ(mkdir(dir.c_str(), 0755), 0);
  ASSERT_EQ(chmod(dir.c_str(), 0755), 0);  // whatever the umask
  try {
    ConsoleServer server(dir + "/console.sock");
    FAIL() << "a 0755 directory was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the socket directory " + dir + " is mode 0755; the console needs an owner-only "
                                    "directory (chmod 700 " + dir + ")"));
  }
}

TEST(ConsoleServer, RefusesAPathThatIsNotASocket) {
  test::TempDir tmp("bws-console-file");
  const std::string path = (tmp.path() / "console.sock").string();
  std::ofstream(path) << "not a socket";
  try {
    ConsoleServer server(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("console: " + path + " exists and is not a socket; refusing to replace it"));
  }
  std::ifstream in(path);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "not a socket") << "the file is left alone";
}

TEST(ConsoleServer, ReplacesAStaleSocketButNotALiveOne) {
  test::TempDir tmp("bws-console-stale");
  const std::string path = (tmp.path() / "console.sock").string();
  {  // A socket file nobody listens on any more (a crashed session).
    const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    close(fd);
  }
  ConsoleServer live(path);
  try {
    ConsoleServer second(path);
    FAIL() << "a live socket was replaced";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("console: " + path + " is in use (another session's console is listening there)"));
  }
}

// A session folder deep in a data tree: the socket stays where it was asked
// for, and a client reaches it by the same long path.
TEST(ConsoleServer, APathLongerThanASocketAddressIsReachedThroughItsDirectory) {
  test::TempDir tmp("bws-console-long");
  std::filesystem::path dir = tmp.path();
  for (int i = 0; i < 4; ++i) dir /= std::string(40, static_cast<char>('a' + i));
  std::filesystem::create_directories(dir);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
  const std::string path = (dir / "console.sock").string();
  ASSERT_GT(path.size(), sizeof(sockaddr_un{}.sun_path));
  {
    ConsoleServer server(path);
    EXPECT_TRUE(std::filesystem::is_socket(path));
    EXPECT_EQ(server.path(), path);
    test::ConsoleClient client(path);
    auto e = poll(server);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].kind, Kind::Connected);
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "the server removes its socket file";
}

TEST(ConsoleServer, RefusesAFileNameTooLongForASocket) {
  test::TempDir tmp("bws-console-longname");
  const std::string path = (tmp.path() / (std::string(110, 'x') + ".sock")).string();
  EXPECT_THAT([&] { ConsoleServer s(path); },
              ::testing::ThrowsMessage<Error>(HasSubstr("a Unix socket's file name must be well under 108")));
}

TEST(ConsoleServer, OneClientAtATimeASecondIsToldBusy) {
  test::TempDir tmp("bws-console-busy");
  const std::string path = (tmp.path() / "console.sock").string();
  ConsoleServer server(path);
  test::ConsoleClient first(path);
  auto e = poll(server);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, Kind::Connected);
  EXPECT_TRUE(server.connected());

  test::ConsoleClient second(path);
  e = poll(server);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, Kind::Refused);
  const auto lines = second.lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "busy console busy: another client is connected to " + path + " (one console at a time)");
  EXPECT_TRUE(second.eof()) << "the second client is closed";
  EXPECT_TRUE(server.connected()) << "the first keeps its console";
}

TEST(ConsoleServer, LinesBecomeEventsAndRepliesGoBackEscaped) {
  test::TempDir tmp("bws-console-lines");
  const std::string path = (tmp.path() / "console.sock").string();
  ConsoleServer server(path);
  test::ConsoleClient client(path);
  poll(server);
  client.send("eval " + escape("x = 1\nreturn x"));
  client.send("ping");
  client.send("bogus");
  client.send("quit");
  const auto e = poll(server);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].kind, Kind::Eval);
  EXPECT_EQ(e[0].text, "x = 1\nreturn x");
  EXPECT_EQ(e[1].kind, Kind::Ping);
  EXPECT_EQ(e[2].kind, Kind::Quit);
  server.send("ok", "a\nb");
  server.flush();
  const auto lines = client.lines();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "error console:1: unknown request 'bogus' (expected eval, ping or quit)");
  EXPECT_EQ(lines[1], "ok a\\nb");
}

TEST(ConsoleServer, AClosedClientIsReportedAndANewOneAccepted) {
  test::TempDir tmp("bws-console-close");
  const std::string path = (tmp.path() / "console.sock").string();
  ConsoleServer server(path);
  {
    test::ConsoleClient client(path);
    poll(server);
    client.send("eval 1");  // a last line before the close still counts
  }
  auto e = poll(server);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].kind, Kind::Eval);
  EXPECT_EQ(e[1].kind, Kind::Disconnected);
  EXPECT_EQ(e[1].text, "the client closed the connection");
  EXPECT_FALSE(server.connected());
  test::ConsoleClient again(path);
  e = poll(server);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, Kind::Connected);
}

}  // namespace
}  // namespace bws::console
