#!/usr/bin/env python3
"""Generate the C++ channel table, CSV writers and test patterns from the
bws LCM message definitions (engine/msgs/*.lcm).

Why a generator: lcm-gen emits the wire encoders, but capture also needs one
CSV row per message, and hand-written per-message CSV code drifts from the
.lcm files. Reading the SAME .lcm files here keeps one source of truth: a field
added to a message appears in its CSV column list and in the test pattern at
the next build.

Each .lcm file holds exactly one struct, starts with `package bws;`, names its
channel in a `// @channel NAME` comment, and its first field is
`int64_t utime`. Arrays must have literal sizes (CSV columns are fixed).
Violations stop the build with the file and line.

Outputs (into --out, normally <build>/engine/msgs/include/bws):
  channels.hpp  channel-name constants, Msg -> channel trait, X-macro list
  csv.hpp/.cpp  bws::csv::Csv<Msg>::header()/row()
  pattern.hpp   bws::msgs_pattern::fill(Msg&, k): distinct values in every field (tests)
  texts.hpp     bws::texts::encodable(msg, copy): the message with a NUL in any string
                field written as the four characters \\x00 (see there why)
"""
import argparse
import os
import re
import sys

PRIMITIVES = {
    # lcm type: (C++ type, csv put function, pattern kind)
    "int8_t": ("int8_t", "put_int", "int8"),
    "int16_t": ("int16_t", "put_int", "int16"),
    "int32_t": ("int32_t", "put_int", "int32"),
    "int64_t": ("int64_t", "put_int", "int64"),
    "byte": ("uint8_t", "put_int", "byte"),
    "float": ("float", "put_float", "float"),
    "double": ("double", "put_double", "double"),
    "boolean": ("int8_t", "put_bool", "bool"),
    "string": ("std::string", "put_string", "string"),
}


class GenError(Exception):
    pass


class Field:
    def __init__(self, lcm_type, name, dims, line):
        self.lcm_type, self.name, self.dims, self.line = lcm_type, name, dims, line


class Message:
    def __init__(self, path):
        self.path = path
        self.package = None
        self.name = None
        self.channel = None
        self.fields = []


def _strip_comments(text):
    """Removes // and /* */ comments but keeps newlines, so line numbers stay right."""
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def parse(path):
    with open(path, encoding="utf-8") as f:
        raw = f.read()
    msg = Message(path)
    for lineno, line in enumerate(raw.splitlines(), 1):
        m = re.match(r"\s*//\s*@channel\s+(\S+)\s*$", line)
        if m:
            if msg.channel is not None:
                raise GenError(f"{path}:{lineno}: second @channel annotation")
            msg.channel = m.group(1)
    if msg.channel is None:
        raise GenError(f"{path}:1: missing '// @channel NAME' annotation")
    if not re.fullmatch(r"BWS_[A-Z0-9_]+", msg.channel):
        raise GenError(f"{path}: channel '{msg.channel}' must look like BWS_NAME")

    text = _strip_comments(raw)
    # Statements end with ';' or are braces; track line numbers by offsets.
    pos = 0
    in_struct = False
    for m in re.finditer(r"[^;{}]*[;{}]", text):
        stmt = m.group(0)
        line = text.count("\n", 0, m.start() + len(stmt) - len(stmt.lstrip())) + 1
        body = " ".join(stmt[:-1].split())
        term = stmt[-1]
        pos = m.end()
        if term == "{":
            sm = re.fullmatch(r"struct\s+([A-Za-z_]\w*)", body)
            if not sm or in_struct:
                raise GenError(f"{path}:{line}: expected 'struct NAME {{', got '{body}'")
            if msg.name is not None:
                raise GenError(f"{path}:{line}: one struct per .lcm file (second: {sm.group(1)})")
            msg.name = sm.group(1)
            in_struct = True
            continue
        if term == "}":
            if not in_struct or body:
                raise GenError(f"{path}:{line}: unexpected '}}'")
            in_struct = False
            continue
        if not in_struct:
            pm = re.fullmatch(r"package\s+([A-Za-z_][\w.]*)", body)
            if not pm:
                raise GenError(f"{path}:{line}: expected 'package NAME;', got '{body}'")
            msg.package = pm.group(1)
            continue
        if body.startswith("const "):
            continue  # constants carry no per-message data: no CSV column
        fm = re.fullmatch(r"([A-Za-z_][\w.]*)\s+([A-Za-z_]\w*)((?:\s*\[[^\]]*\])*)", body)
        if not fm:
            raise GenError(f"{path}:{line}: cannot parse field '{body}'")
        lcm_type, name, dims_text = fm.groups()
        if lcm_type not in PRIMITIVES:
            raise GenError(f"{path}:{line}: field '{name}': type '{lcm_type}' is not a primitive "
                           "(nested types are not supported by the CSV generator)")
        dims = []
        for d in re.findall(r"\[([^\]]*)\]", dims_text):
            d = d.strip()
            if not d.isdigit() or int(d) <= 0:
                raise GenError(f"{path}:{line}: field '{name}': array size '{d}' must be a positive "
                               "literal (variable-length arrays have no fixed CSV columns)")
            dims.append(int(d))
        msg.fields.append(Field(lcm_type, name, dims, line))
    if text[pos:].strip():
        raise GenError(f"{path}: trailing text '{text[pos:].strip()[:40]}'")
    if in_struct:
        raise GenError(f"{path}: struct not closed")
    if msg.package != "bws":
        raise GenError(f"{path}: package must be 'bws', got '{msg.package}'")
    if msg.name is None:
        raise GenError(f"{path}: no struct")
    stem = os.path.splitext(os.path.basename(path))[0]
    if stem != msg.name:
        raise GenError(f"{path}: file name must match the struct name '{msg.name}'")
    if not msg.fields or msg.fields[0].lcm_type != "int64_t" or msg.fields[0].name != "utime" \
            or msg.fields[0].dims:
        raise GenError(f"{path}: the first field must be 'int64_t utime' (session clock, us)")
    return msg


def _elements(field):
    """(column suffix, C++ index expression) per element, row-major like lcm's encoding."""
    out = [("", "")]
    for d in field.dims:
        out = [(s + f"_{i}", e + f"[{i}]") for s, e in out for i in range(d)]
    return out


# How a row writes one cell (csv_format.hpp RowWriter) and the most
# characters it can take (kMax*Chars there; text grows the row itself).
ROW_CELL = {
    "put_int": ("w.num(static_cast<int64_t>({}))", 20),
    "put_float": ("w.num({})", 15),
    "put_double": ("w.num({})", 24),
    "put_bool": ("w.boolean({})", 1),
    "put_string": ("w.text({})", 0),
}


HEADER_NOTE = "// GENERATED by tools/lcm_csv_gen.py from engine/msgs/*.lcm. Do not edit.\n"


def gen_channels(msgs):
    o = ["#pragma once", HEADER_NOTE.rstrip(),
         "// Channel names and the message type carried on each channel (one type per channel).",
         "", "#include <array>", "#include <string_view>", ""]
    o += [f'#include "bws/{m.name}.hpp"' for m in msgs]
    o += ["", "namespace bws {", "namespace channels {"]
    o += [f'inline constexpr char {m.channel}[] = "{m.channel}";' for m in msgs]
    o += ["", "struct ChannelInfo {", "  std::string_view channel;", "  std::string_view type_name;",
          "};", f"inline constexpr std::array<ChannelInfo, {len(msgs)}> kAll{{{{"]
    o += [f'    {{"{m.channel}", "{m.name}"}},' for m in msgs]
    o += ["}};", "}  // namespace channels", "",
          "// Msg -> its channel: channel_of<imu_sample_t>::name == \"BWS_IMU\".",
          "template <class Msg>", "struct channel_of;"]
    for i, m in enumerate(msgs):
        o += [f"template <>", f"struct channel_of<{m.name}> {{",
              f"  static constexpr const char* name = channels::{m.channel};",
              f"  static constexpr int index = {i};  // position in channels::kAll", "};"]
    o += ["template <class Msg>", "inline constexpr const char* channel_of_v = channel_of<Msg>::name;",
          "", "}  // namespace bws", "",
          "// X(CHANNEL, type) for every channel, for code that must visit all of them.",
          "#define BWS_FOR_EACH_CHANNEL(X) \\"]
    o += [f"  X({m.channel}, {m.name}) \\" for m in msgs]
    o += ["", ""]
    return "\n".join(o)


def gen_csv_hpp(msgs):
    o = ["#pragma once", HEADER_NOTE.rstrip(),
         "// One CSV row per message. Header names come from the .lcm field names (units",
         "// included); arrays flatten row-major as name_i or name_i_j. Rows are",
         "// formatted by msgs/csv_format.hpp (shortest round-trip numbers), so the same",
         "// values always give the same bytes. Both calls append to `out` and end the line.",
         "", "#include <string>", "", '#include "bws/channels.hpp"', "",
         "namespace bws {", "namespace csv {", "", "template <class Msg>", "struct Csv;", ""]
    for m in msgs:
        ncols = sum(len(_elements(f)) for f in m.fields)
        o += ["template <>", f"struct Csv<{m.name}> {{",
              f"  static constexpr int kColumns = {ncols};",
              "  static void header(std::string& out);",
              f"  static void row(std::string& out, const {m.name}& m);", "};", ""]
    o += ["}  // namespace csv", "}  // namespace bws", ""]
    return "\n".join(o)


def gen_csv_cpp(msgs):
    o = [HEADER_NOTE.rstrip(), '#include "bws/csv.hpp"', "", '#include "msgs/csv_format.hpp"', "",
         "namespace bws {", "namespace csv {", ""]
    for m in msgs:
        # utime's unit goes in the CSV header as every other field's does in its
        # name (the LCM field keeps the name LCM's tools expect).
        cols = [("utime_us" if f.name == "utime" else f.name) + s for f in m.fields for s, _ in _elements(f)]
        o += [f"void Csv<{m.name}>::header(std::string& out) {{",
              f'  out += "{",".join(cols)}\\n";', "}", "",
              f"void Csv<{m.name}>::row(std::string& out, const {m.name}& m) {{"]
        cells, width = [], 1  # the newline
        for f in m.fields:
            put = PRIMITIVES[f.lcm_type][1]
            for _, idx in _elements(f):
                v = f"m.{f.name}{idx}"
                if cells:
                    cells.append("  w.comma();")
                    width += 1
                call, chars = ROW_CELL[put]
                cells.append("  " + call.format(v) + ";")
                width += chars
        o += [f"  RowWriter w(out, {width});  // the widest numeric row: see csv_format.hpp"]
        o += cells + ["  w.end_line();", "}", ""]
    o += ["}  // namespace csv", "}  // namespace bws", ""]
    return "\n".join(o)


def gen_pattern(msgs):
    o = ["#pragma once", HEADER_NOTE.rstrip(),
         "// Test patterns: fill(msg, k) gives every element of every field a distinct,",
         "// reproducible value derived from k, so a test can tell fields apart and catch",
         "// a swapped or dropped column. utime = 1000 * k + 1 (increasing in k).",
         "// Doubles are non-terminating binary fractions (x / 7) to exercise",
         "// shortest round-trip formatting; strings contain ',' and '\"' for CSV quoting.",
         "", "#include <cstdint>", "#include <string>", "", '#include "bws/channels.hpp"', "",
         "namespace bws {", "namespace msgs_pattern {", ""]
    for m in msgs:
        o += [f"inline void fill({m.name}& m, int64_t k) {{"]
        j = 0
        for f in m.fields:
            kind = PRIMITIVES[f.lcm_type][2]
            for _, idx in _elements(f):
                j += 1
                lhs = f"m.{f.name}{idx}"
                if f.name == "utime":
                    o.append(f"  {lhs} = 1000 * k + 1;")
                elif kind in ("double", "float"):
                    o.append(f"  {lhs} = static_cast<{PRIMITIVES[f.lcm_type][0]}>"
                             f"((static_cast<double>(k) * 1000.0 + {j}.0) / 7.0 - 50.0);")
                elif kind == "bool":
                    o.append(f"  {lhs} = static_cast<int8_t>((k + {j}) % 2);")
                elif kind == "string":
                    o.append(f'  {lhs} = "k" + std::to_string(k) + ",f{j} \\"q\\"";')
                elif kind == "byte":
                    o.append(f"  {lhs} = static_cast<uint8_t>((k * 37 + {j}) % 256);")
                elif kind == "int8":
                    o.append(f"  {lhs} = static_cast<int8_t>((k * 37 + {j}) % 200 - 100);")
                elif kind == "int16":
                    o.append(f"  {lhs} = static_cast<int16_t>((k * 3701 + {j}) % 60000 - 30000);")
                elif kind == "int32":
                    o.append(f"  {lhs} = static_cast<int32_t>((k * 370001 + {j}) % 2000000000 - 1000000000);")
                else:
                    o.append(f"  {lhs} = k * 3700000001LL + {j} - 4000000000LL;")
        o += ["}", ""]
    o += ["}  // namespace msgs_pattern", "}  // namespace bws", ""]
    return "\n".join(o)


def gen_texts(msgs):
    o = ["#pragma once", HEADER_NOTE.rstrip(),
         "// Why: lcm-gen's C++ encoder sizes a string field by size() but writes it only",
         "// up to its first NUL, so a text holding a NUL (a script's error(\"a\\0b\"), a",
         "// console line) gave a message that does not decode, and the capture failed.",
         "// Every message passes through encodable() before it is encoded: one whose",
         "// string fields hold a NUL is copied with each NUL written as the four",
         "// characters \\x00 (how bws shows control characters anyway). Messages",
         "// without string fields are returned as they are, at no cost.",
         "", "#include <optional>", "#include <string>", "", '#include "bws/channels.hpp"',
         '#include "core/text.hpp"  // escape_nul', "",
         "namespace bws {", "namespace texts {", "",
         "inline bool holds_nul(const std::string& s) { return s.find('\\0') != std::string::npos; }", "",
         "// The string fields of each message type (none: nothing to do).",
         "template <class Msg>", "inline bool any_text_holds_nul(const Msg&) { return false; }",
         "template <class Msg>", "inline void escape_nul_in_texts(Msg&) {}"]
    for m in msgs:
        texts = [f"m.{f.name}{idx}" for f in m.fields if f.lcm_type == "string" for _, idx in _elements(f)]
        if not texts:
            continue
        o += ["template <>", f"inline bool any_text_holds_nul(const {m.name}& m) {{",
              "  return " + " || ".join(f"holds_nul({t})" for t in texts) + ";", "}",
              "template <>", f"inline void escape_nul_in_texts({m.name}& m) {{"]
        o += [f"  escape_nul({t});" for t in texts]
        o += ["}"]
    o += ["", "// msg itself, or (when a text holds a NUL) *copy made from it with the NULs escaped.",
          "template <class Msg>", "const Msg& encodable(const Msg& msg, std::optional<Msg>& copy) {",
          "  if (!any_text_holds_nul(msg)) return msg;", "  copy.emplace(msg);",
          "  escape_nul_in_texts(*copy);", "  return *copy;", "}", "",
          "}  // namespace texts", "}  // namespace bws", ""]
    return "\n".join(o)


def write_if_changed(path, text):
    """Leaves an unchanged file alone so dependants are not rebuilt needlessly."""
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="output directory (…/include/bws)")
    ap.add_argument("lcm", nargs="+", help=".lcm files")
    args = ap.parse_args(argv)
    try:
        msgs = [parse(p) for p in sorted(args.lcm)]
        seen = {}
        for m in msgs:
            if m.channel in seen:
                raise GenError(f"{m.path}: channel {m.channel} already used by {seen[m.channel]}")
            seen[m.channel] = m.path
    except (GenError, OSError) as e:
        print(f"lcm_csv_gen: error: {e}", file=sys.stderr)
        return 1
    os.makedirs(args.out, exist_ok=True)
    write_if_changed(os.path.join(args.out, "channels.hpp"), gen_channels(msgs))
    write_if_changed(os.path.join(args.out, "csv.hpp"), gen_csv_hpp(msgs))
    write_if_changed(os.path.join(args.out, "csv.cpp"), gen_csv_cpp(msgs))
    write_if_changed(os.path.join(args.out, "pattern.hpp"), gen_pattern(msgs))
    write_if_changed(os.path.join(args.out, "texts.hpp"), gen_texts(msgs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
