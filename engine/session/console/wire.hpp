#pragma once
// The console's line protocol (docs/console.md), shared by the server
// (ConsoleServer) and the client (`bws console`). One request or reply per
// line, "\n"-terminated; inside a line, payloads are escaped so a multi-line
// Lua chunk or reply stays one line: "\\" -> "\\\\", newline -> "\\n", CR -> "\\r".
//
//   client -> server           server -> client
//   eval <escaped chunk>       hello bws-console 1 <escaped session dir>   (on connect)
//   ping                       ok <escaped text>      the values, tab-separated, and what print() wrote
//   quit                       error <escaped text>   "console:1: message"
//                              more                   the chunk is incomplete: send it again with the next line
//                              busy <text>            another client is connected (then closed)
//                              bye <text>             the session ends / the server closes (then closed)
// Every eval gets exactly one reply; ping (the heartbeat, every 100 ms) and
// quit get none.

#include <cstddef>
#include <string>

namespace bws::console {

inline constexpr const char* kHello = "hello bws-console 1";
inline constexpr std::size_t kMaxLineBytes = 256 * 1024;  // longer lines end the connection
inline constexpr double kHeartbeatPeriodS = 0.1;          // the client's ping period

std::string escape(const std::string& text);
std::string unescape(const std::string& text);

// "verb rest" -> verb and rest ("" when the line is the verb alone).
void split_verb(const std::string& line, std::string* verb, std::string* rest);

}  // namespace bws::console
