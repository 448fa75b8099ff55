#!/usr/bin/python3
"""The report pages as headless Chromium renders them (issue 6, section 4).

usage: report_page.py BWS_REPORT_FIXTURE CHROMIUM WORKDIR

The fixture writes a synthetic session report, a comparison report and
expected.json (what the analysis values are). For each page this checks the
DOM Chromium built (--dump-dom): the title, one <svg> per expected figure
(by data-kind), no "NaN"/"undefined" anywhere in the text, the header fields,
and every metric cell against the analysis value (the text rounded to the
shown decimals, data-mean to 1e-9). Then a --screenshot must be non-blank
(luminance variance) and show the plot colours (paretic red, non-paretic blue).

A missing chromium FAILS (exit 1) naming the Debian package: CI installs it.
Standard library only (the PNG is decoded with zlib).
"""
import html.parser
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

CHROME_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                "--disable-dev-shm-usage", "--no-first-run", "--user-data-dir="]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


class Dom(html.parser.HTMLParser):
    """Collects the title, the <svg> elements, the text and the metric cells."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.title = None
        self.svgs = []          # attribute dicts
        self.text = []          # every text node
        self.cells = []         # [attrs, text] of td.metric
        self.fields = {}        # header dd[data-field] -> text
        self._stack = []        # open tags whose text we collect

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "svg":
            self.svgs.append(a)
        if tag == "title" and self.title is None:
            self._stack.append(("title", a, []))
        elif tag == "td" and "metric" in (a.get("class") or "").split():
            self._stack.append(("cell", a, []))
        elif tag == "dd" and "data-field" in a:
            self._stack.append(("field", a, []))

    def handle_endtag(self, tag):
        if not self._stack:
            return
        kind, a, parts = self._stack[-1]
        if (kind == "title" and tag == "title") or (kind == "cell" and tag == "td") or (kind == "field" and tag == "dd"):
            self._stack.pop()
            text = "".join(parts).strip()
            if kind == "title":
                self.title = text
            elif kind == "cell":
                self.cells.append((a, text))
            else:
                self.fields[a["data-field"]] = text

    def handle_data(self, data):
        self.text.append(data)
        for _, _, parts in self._stack:
            parts.append(data)


def chromium(binary, args, timeout=120):
    r = subprocess.run([binary] + CHROME_FLAGS + args, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        fail("%s %s exited %d: %s" % (binary, " ".join(args), r.returncode, r.stderr.strip()[-800:]))
    return r.stdout


def decimals_of(text):
    m = re.match(r"^-?\d+(?:\.(\d+))?", text)
    return len(m.group(1) or "") if m else None


def check_cell(a, text, want, where):
    """The cell text is the analysis value rounded to its decimals; data-* carry the full value."""
    if "plain" in want:
        d = decimals_of(text)
        if d is None or abs(float(text) - want["plain"]) > 0.5 * 10 ** -d + 1e-12:
            fail("%s: page shows %r, analysis %r" % (where, text, want["plain"]))
        return
    if want["mean"] is None:
        if text != "n/a":
            fail("%s: expected n/a, page shows %r" % (where, text))
        return
    m = re.match(r"^(-?\d+(?:\.\d+)?)(?: \u00b1 (-?\d+(?:\.\d+)?))? \(n=(\d+)\)$", text)
    if not m:
        fail("%s: cell text %r is not 'mean \u00b1 sd (n=N)'" % (where, text))
    d = decimals_of(m.group(1))
    half = 0.5 * 10 ** -d + 1e-12
    if abs(float(m.group(1)) - want["mean"]) > half:
        fail("%s: page mean %s, analysis %r (shown to %d decimals)" % (where, m.group(1), want["mean"], d))
    if want["sd"] is not None:
        if m.group(2) is None or abs(float(m.group(2)) - want["sd"]) > half:
            fail("%s: page SD %s, analysis %r" % (where, m.group(2), want["sd"]))
    if int(m.group(3)) != want["n"]:
        fail("%s: page n=%s, analysis n=%d" % (where, m.group(3), want["n"]))
    if abs(float(a["data-mean"]) - want["mean"]) > 1e-9:
        fail("%s: data-mean %s, analysis %r" % (where, a["data-mean"], want["mean"]))


def check_dom(binary, page, expect):
    dom_text = chromium(binary, ["--dump-dom", "file://" + page])
    dom = Dom()
    dom.feed(dom_text)
    if dom.title != expect["title"]:
        fail("%s: title %r, expected %r" % (page, dom.title, expect["title"]))
    kinds = {}
    for s in dom.svgs:
        kinds[s.get("data-kind")] = kinds.get(s.get("data-kind"), 0) + 1
    for kind, n in expect["figures"].items():
        if kinds.get(kind, 0) != n:
            fail("%s: %d figures of kind %r, expected %d (all: %r)" % (page, kinds.get(kind, 0), kind, n, kinds))
    if sum(kinds.values()) != sum(expect["figures"].values()):
        fail("%s: %d figures, expected %d (%r)" % (page, sum(kinds.values()), sum(expect["figures"].values()), kinds))
    ids = [s.get("id") for s in dom.svgs]
    if len(set(ids)) != len(ids):
        fail("%s: duplicate figure ids %r" % (page, ids))
    text = "".join(dom.text)
    for bad in ("NaN", "undefined", "Infinity"):
        if bad in text or bad in dom_text:
            i = dom_text.find(bad)
            fail("%s: %r on the page: ...%s..." % (page, bad, dom_text[max(0, i - 120):i + 40]))
    for field, value in expect.get("header", {}).items():
        if dom.fields.get(field) != value:
            fail("%s: header %r is %r, expected %r" % (page, field, dom.fields.get(field), value))
    metrics = expect.get("metrics", [])
    by_key = {(a.get("data-condition"), a.get("data-metric"), a.get("data-side")): (a, t) for a, t in dom.cells}
    for want in metrics:
        key = (want["condition"], want["metric"], want["side"])
        if key not in by_key:
            fail("%s: no metric cell %r" % (page, key))
        a, t = by_key[key]
        check_cell(a, t, want, "%s %r" % (os.path.basename(page), key))
    return len(dom.svgs), len(metrics)


def png_pixels(path):
    """(width, height, channels, rows) of an 8-bit RGB/RGBA PNG, rows unfiltered."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail("%s: not a PNG" % path)
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = ihdr
    if depth != 8 or ctype not in (2, 6) or interlace != 0:
        fail("%s: PNG depth %d colour type %d interlace %d not handled" % (path, depth, ctype, interlace))
    ch = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = w * ch
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for i in range(ch, stride):
                line[i] = (line[i] + line[i - ch]) & 0xFF
        elif f == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 0xFF
        elif f == 3:
            for i in range(stride):
                left = line[i - ch] if i >= ch else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 0xFF
        elif f == 4:
            for i in range(stride):
                a = line[i - ch] if i >= ch else 0
                b = prev[i]
                c = prev[i - ch] if i >= ch else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(line)
        prev = line
    return w, h, ch, rows


def check_screenshot(binary, page, png):
    if os.path.exists(png):
        os.remove(png)
    chromium(binary, ["--screenshot=" + png, "--window-size=1200,1500", "file://" + page])
    if not os.path.exists(png):
        fail("%s: chromium wrote no screenshot" % png)
    w, h, ch, rows = png_pixels(png)
    n = s = s2 = 0
    colours = {"paretic red #d62728": (0xD6, 0x27, 0x28), "non-paretic blue #1f77b4": (0x1F, 0x77, 0xB4)}
    found = dict.fromkeys(colours, 0)
    for y in range(0, h, 2):
        line = rows[y]
        for x in range(0, w * ch, ch * 2):
            r, g, b = line[x], line[x + 1], line[x + 2]
            lum = 0.299 * r + 0.587 * g + 0.114 * b
            n += 1
            s += lum
            s2 += lum * lum
            for name, (cr, cg, cb) in colours.items():
                if abs(r - cr) < 24 and abs(g - cg) < 24 and abs(b - cb) < 24:
                    found[name] += 1
    var = s2 / n - (s / n) ** 2
    if var < 100:
        fail("%s: screenshot looks blank (luminance variance %.1f)" % (png, var))
    for name, k in found.items():
        if k < 20:
            fail("%s: the %s lines are not visible (%d sampled pixels)" % (png, name, k))
    return w, h, var, found


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    fixture, binary, work = sys.argv[1:]
    if shutil.which(binary) is None:
        fail("chromium not found ('%s'): install Debian's chromium package (tools/install-deps)" % binary)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    subprocess.run([fixture, work], check=True, capture_output=True)
    expected = json.load(open(os.path.join(work, "expected.json")))
    for name in ("session", "comparison"):
        e = expected[name]
        figures, cells = check_dom(binary, e["file"], e)
        print("%s: %d figures, %d metric cells match the analysis" % (name, figures, cells))
    w, h, var, found = check_screenshot(binary, expected["session"]["file"], os.path.join(work, "session.png"))
    print("screenshot %dx%d, luminance variance %.0f, colour pixels %r" % (w, h, var, found))
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
