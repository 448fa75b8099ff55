#include "report/svg.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace bws::report::svg {
namespace {

// Pixel coordinates: 0.1 px is below what a screen shows and keeps files small.
std::string px(double v) { return num(v, 1); }

// Legend and label widths are estimated, not measured (no font metrics in a
// plain SVG): about 6.2 px per character at the 11 px font used.
double text_width(const std::string& s) { return 6.2 * static_cast<double>(s.size()); }

std::string text(double x, double y, const std::string& content, const std::string& attrs) {
  return "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\"" + (attrs.empty() ? "" : " " + attrs) + ">" +
         escape(content) + "</text>\n";
}

std::string open_svg(const PlotSpec& spec) {
  if (spec.width <= 0 || spec.height <= 0)
    throw Error("svg plot '" + spec.id + "': size " + std::to_string(spec.width) + "x" +
                std::to_string(spec.height) + " px must be positive");
  const std::string w = std::to_string(spec.width), h = std::to_string(spec.height);
  // No xmlns: inline in HTML5 the parser puts <svg> in the SVG namespace itself.
  std::string s = "<svg class=\"plot\" id=\"" + escape(spec.id) +
                  "\" data-kind=\"" + escape(spec.kind) + "\" width=\"" + w + "\" height=\"" + h +
                  "\" viewBox=\"0 0 " + w + " " + h + "\" role=\"img\" aria-label=\"" + escape(spec.title) +
                  "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  s += "<rect width=\"" + w + "\" height=\"" + h + "\" fill=\"#ffffff\"/>\n";
  s += text(spec.width / 2.0, 16, spec.title, "class=\"title\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\"");
  return s;
}

struct LegendEntry {
  std::string label, color;
  bool dashed = false;
  bool box = false;  // filled square (bars, phases) instead of a line
};

// Rows under the title, wrapped to the plot width; the plot area moves down by
// 12 px per extra row (legend_rows), so the legend never covers the data.
template <class Emit>
int layout_legend(const std::vector<LegendEntry>& entries, double left, double right, Emit emit) {
  double x = left, y = 31;
  int rows = entries.empty() ? 0 : 1;
  for (const auto& e : entries) {
    const double w = 22 + text_width(e.label) + 14;
    if (x > left && x + w > right) {
      x = left;
      y += 12;
      ++rows;
    }
    emit(e, x, y);
    x += w;
  }
  return rows;
}

double legend_shift(const std::vector<LegendEntry>& entries, double left, double right) {
  const int rows = layout_legend(entries, left, right, [](const LegendEntry&, double, double) {});
  return 12.0 * std::max(rows - 1, 0);
}

std::string legend(const std::vector<LegendEntry>& entries, double left, double right) {
  std::string s = "<g class=\"legend\">\n";
  layout_legend(entries, left, right, [&](const LegendEntry& e, double x, double y) {
    if (e.box) {
      s += "<rect x=\"" + px(x) + "\" y=\"" + px(y - 8) + "\" width=\"16\" height=\"9\" fill=\"" + escape(e.color) + "\"/>\n";
    } else {
      s += "<line x1=\"" + px(x) + "\" y1=\"" + px(y - 4) + "\" x2=\"" + px(x + 16) + "\" y2=\"" + px(y - 4) +
           "\" stroke=\"" + escape(e.color) + "\" stroke-width=\"2\"" + (e.dashed ? " stroke-dasharray=\"5,3\"" : "") + "/>\n";
    }
    s += text(x + 20, y, e.label, "class=\"legend-label\"");
  });
  return s + "</g>\n";
}

std::string axes(const Frame& f, const PlotSpec& spec) {
  std::string s = "<g class=\"axes\">\n";
  for (double v : f.y_ticks().values) {
    const double y = f.py(v);
    s += "<line x1=\"" + px(f.left()) + "\" y1=\"" + px(y) + "\" x2=\"" + px(f.right()) + "\" y2=\"" + px(y) +
         "\" stroke=\"#e3e3e3\"/>\n";
    s += text(f.left() - 5, y + 4, num(v, f.y_ticks().decimals), "class=\"tick-y\" text-anchor=\"end\"");
  }
  for (double v : f.x_ticks().values) {
    const double x = f.px(v);
    s += "<line x1=\"" + px(x) + "\" y1=\"" + px(f.bottom()) + "\" x2=\"" + px(x) + "\" y2=\"" + px(f.bottom() + 4) +
         "\" stroke=\"#333333\"/>\n";
    s += text(x, f.bottom() + 16, num(v, f.x_ticks().decimals), "class=\"tick-x\" text-anchor=\"middle\"");
  }
  s += "<rect x=\"" + px(f.left()) + "\" y=\"" + px(f.top()) + "\" width=\"" + px(f.right() - f.left()) +
       "\" height=\"" + px(f.bottom() - f.top()) + "\" fill=\"none\" stroke=\"#333333\"/>\n";
  s += text((f.left() + f.right()) / 2, f.bottom() + 32, spec.x_label, "class=\"axis-label\" text-anchor=\"middle\"");
  const double cy = (f.top() + f.bottom()) / 2;
  s += text(14, cy, spec.y_label,
            "class=\"axis-label\" text-anchor=\"middle\" transform=\"rotate(-90 14 " + px(cy) + ")\"");
  return s + "</g>\n";
}

bool finite(double v) { return std::isfinite(v); }

struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void add(double v) {
    if (!finite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

void check_series(const PlotSpec& spec, const Series& s) {
  if (s.x.size() != s.y.size() || (!s.sd.empty() && s.sd.size() != s.y.size()))
    throw Error("svg plot '" + spec.id + "': series '" + s.label + "' has " + std::to_string(s.x.size()) + " x, " +
                std::to_string(s.y.size()) + " y and " + std::to_string(s.sd.size()) +
                " sd values (x and y must match; sd empty or matching)");
}

// Runs of consecutive indices where `ok(i)` holds: the pieces a NaN splits a line into.
template <class Ok>
std::vector<std::pair<size_t, size_t>> runs(size_t n, Ok ok) {
  std::vector<std::pair<size_t, size_t>> out;
  size_t i = 0;
  while (i < n) {
    while (i < n && !ok(i)) ++i;
    const size_t b = i;
    while (i < n && ok(i)) ++i;
    if (i > b) out.push_back({b, i});
  }
  return out;
}

std::string lines(const PlotSpec& spec, const std::vector<Series>& series, bool markers, double stroke_width) {
  for (const auto& s : series) check_series(spec, s);
  Range xr, yr;
  for (const auto& s : series) {
    for (size_t i = 0; i < s.y.size(); ++i) {
      if (!finite(s.x[i]) || !finite(s.y[i])) continue;
      xr.add(s.x[i]);
      yr.add(s.y[i]);
      if (!s.sd.empty() && finite(s.sd[i])) {
        yr.add(s.y[i] - s.sd[i]);
        yr.add(s.y[i] + s.sd[i]);
      }
    }
  }
  const bool no_data = xr.empty();
  const Ticks xt = spec.x_lo < spec.x_hi ? nice_ticks(spec.x_lo, spec.x_hi) : nice_ticks(no_data ? 0 : xr.lo, no_data ? 1 : xr.hi);
  const Ticks yt = spec.y_lo < spec.y_hi ? nice_ticks(spec.y_lo, spec.y_hi) : nice_ticks(no_data ? 0 : yr.lo, no_data ? 1 : yr.hi);
  // A fixed range is kept exactly (ticks inside it), not widened to whole steps.
  Ticks xa = xt, ya = yt;
  if (spec.x_lo < spec.x_hi) {
    xa.lo = spec.x_lo;
    xa.hi = spec.x_hi;
    xa.values.erase(std::remove_if(xa.values.begin(), xa.values.end(),
                                   [&](double v) { return v < spec.x_lo - 1e-9 || v > spec.x_hi + 1e-9; }),
                    xa.values.end());
  }
  if (spec.y_lo < spec.y_hi) {
    ya.lo = spec.y_lo;
    ya.hi = spec.y_hi;
    ya.values.erase(std::remove_if(ya.values.begin(), ya.values.end(),
                                   [&](double v) { return v < spec.y_lo - 1e-9 || v > spec.y_hi + 1e-9; }),
                    ya.values.end());
  }
  std::vector<LegendEntry> entries;
  for (const auto& se : series) entries.push_back({se.label, se.color, se.dashed, false});
  const double shift = legend_shift(entries, Layout::kLeft, spec.width - Layout::kRight);
  const Frame f(spec.width, spec.height, xa, ya, Layout::kTop + shift);

  std::string s = open_svg(spec);
  s += legend(entries, f.left(), f.right());
  s += axes(f, spec);
  const std::string clip = spec.id + "-clip";
  s += "<clipPath id=\"" + escape(clip) + "\"><rect x=\"" + px(f.left()) + "\" y=\"" + px(f.top()) + "\" width=\"" +
       px(f.right() - f.left()) + "\" height=\"" + px(f.bottom() - f.top()) + "\"/></clipPath>\n";
  s += "<g class=\"data\" clip-path=\"url(#" + escape(clip) + ")\">\n";
  // Bands first, so every line stays visible on top of every band.
  for (const auto& se : series) {
    if (se.sd.empty()) continue;
    const auto ok = [&](size_t i) { return finite(se.x[i]) && finite(se.y[i]) && finite(se.sd[i]); };
    for (const auto& [b, e] : runs(se.y.size(), ok)) {
      if (e - b < 2) continue;
      std::string pts;
      for (size_t i = b; i < e; ++i) pts += px(f.px(se.x[i])) + "," + px(f.py(se.y[i] + se.sd[i])) + " ";
      for (size_t i = e; i-- > b;) pts += px(f.px(se.x[i])) + "," + px(f.py(se.y[i] - se.sd[i])) + (i > b ? " " : "");
      s += "<polygon class=\"band\" data-series=\"" + escape(se.label) + "\" points=\"" + pts + "\" fill=\"" +
           escape(se.color) + "\" fill-opacity=\"0.18\" stroke=\"none\"/>\n";
    }
  }
  for (const auto& se : series) {
    const auto ok = [&](size_t i) { return finite(se.x[i]) && finite(se.y[i]); };
    std::string d;
    std::string dots;
    for (const auto& [b, e] : runs(se.y.size(), ok)) {
      for (size_t i = b; i < e; ++i)
        d += (i == b ? (d.empty() ? "M" : " M") : " L") + px(f.px(se.x[i])) + "," + px(f.py(se.y[i]));
      // A point with missing neighbours on both sides has no line to show it.
      if (markers && e - b == 1)
        dots += "<circle class=\"point\" cx=\"" + px(f.px(se.x[b])) + "\" cy=\"" + px(f.py(se.y[b])) +
                "\" r=\"2.5\" fill=\"" + escape(se.color) + "\"/>\n";
    }
    if (!d.empty())
      s += "<path class=\"line\" data-series=\"" + escape(se.label) + "\" d=\"" + d + "\" fill=\"none\" stroke=\"" +
           escape(se.color) + "\" stroke-width=\"" + num(stroke_width, 1) + "\"" +
           (se.dashed ? " stroke-dasharray=\"5,3\"" : "") + " stroke-linejoin=\"round\"/>\n";
    s += dots;
  }
  s += "</g>\n";
  if (no_data)
    s += text((f.left() + f.right()) / 2, (f.top() + f.bottom()) / 2, "no data",
              "class=\"no-data\" text-anchor=\"middle\" fill=\"#888888\"");
  return s + "</svg>\n";
}

}  // namespace

std::string escape(std::string_view in) {
  static constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD
  std::string out;
  out.reserve(in.size());
  for (size_t i = 0; i < in.size();) {
    const char c = in[i];
    const size_t n = utf8_sequence_length(in, i);
    // Not UTF-8, or a control character other than tab, LF and CR (C0, DEL,
    // C1): XML forbids them and HTML parses them as errors. Labels come from
    // sessions and scripts, which can hold any bytes.
    if (n == 0 || (is_control_character(in, i, n) && c != '\t' && c != '\n' && c != '\r')) {
      out += kReplacement;
      i += n == 0 ? 1 : n;
      continue;
    }
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out.append(in.data() + i, n);
    }
    i += n;
  }
  return out;
}

std::string num(double value, int decimals) {
  if (!std::isfinite(value)) return "n/a";
  decimals = std::clamp(decimals, 0, 12);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  // printf keeps the sign of a value that rounds to zero; the page should not.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

Ticks nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (hi < lo) std::swap(lo, hi);
  if (hi == lo) {
    const double d = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= d;
    hi += d;
  }
  target = std::max(target, 1);
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  const double step = (r <= 1.0 ? 1.0 : r <= 2.0 ? 2.0 : r <= 5.0 ? 5.0 : 10.0) * mag;
  Ticks t;
  t.step = step;
  // The small slack keeps a bound that is a whole step (up to rounding) from
  // gaining an extra, empty interval.
  t.lo = std::floor(lo / step + 1e-9) * step;
  t.hi = std::ceil(hi / step - 1e-9) * step;
  const long n = std::lround((t.hi - t.lo) / step);
  for (long i = 0; i <= n; ++i) {
    double v = t.lo + static_cast<double>(i) * step;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    t.values.push_back(v);
  }
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return t;
}

Frame::Frame(double width, double height, const Ticks& x, const Ticks& y, double top)
    : width_(width), height_(height), top_(top), x_(x), y_(y) {}

double Frame::px(double x) const { return left() + (x - x_.lo) / (x_.hi - x_.lo) * (right() - left()); }
double Frame::py(double y) const { return bottom() - (y - y_.lo) / (y_.hi - y_.lo) * (bottom() - top()); }

std::string line_plot(const PlotSpec& spec, const std::vector<Series>& series) { return lines(spec, series, true, 1.8); }

std::string time_series(const PlotSpec& spec, const std::vector<Series>& series) {
  PlotSpec s = spec;
  if (s.x_label.empty()) s.x_label = "session time [s]";
  return lines(s, series, false, 1.2);
}

std::string bar_chart(const PlotSpec& spec, const std::vector<std::string>& series_labels,
                      const std::vector<std::string>& colors, const std::vector<BarGroup>& groups) {
  const size_t m = series_labels.size();
  if (m == 0 || colors.size() != m)
    throw Error("svg bar chart '" + spec.id + "': " + std::to_string(m) + " series labels and " +
                std::to_string(colors.size()) + " colours (need at least one, one colour each)");
  Range yr;
  yr.add(0.0);
  for (const auto& g : groups) {
    if (g.values.size() != m || (!g.errors.empty() && g.errors.size() != m))
      throw Error("svg bar chart '" + spec.id + "': group '" + g.label + "' has " + std::to_string(g.values.size()) +
                  " values and " + std::to_string(g.errors.size()) + " errors for " + std::to_string(m) + " series");
    for (size_t j = 0; j < m; ++j) {
      yr.add(g.values[j]);
      const double e = g.errors.empty() ? NAN : g.errors[j];
      if (finite(g.values[j]) && finite(e)) {
        yr.add(g.values[j] + e);
        yr.add(g.values[j] - e);
      }
    }
  }
  const Ticks yt = nice_ticks(yr.lo, yr.hi);
  Ticks xt;  // categories, no numeric ticks
  xt.lo = 0;
  xt.hi = std::max<double>(1.0, static_cast<double>(groups.size()));
  xt.values.clear();
  std::vector<LegendEntry> entries;
  for (size_t j = 0; j < m; ++j) entries.push_back({series_labels[j], colors[j], false, true});
  const double shift = legend_shift(entries, Layout::kLeft, spec.width - Layout::kRight);
  const Frame f(spec.width, spec.height, xt, yt, Layout::kTop + shift);

  std::string s = open_svg(spec);
  s += legend(entries, f.left(), f.right());
  s += axes(f, spec);
  s += "<g class=\"data\">\n";
  const double group_w = f.px(1) - f.px(0);
  const double bar_w = group_w * 0.8 / static_cast<double>(m);
  for (size_t g = 0; g < groups.size(); ++g) {
    const double x0 = f.px(static_cast<double>(g)) + group_w * 0.1;
    s += text(x0 + group_w * 0.4, f.bottom() + 16, groups[g].label, "class=\"category\" text-anchor=\"middle\"");
    for (size_t j = 0; j < m; ++j) {
      const double v = groups[g].values[j];
      const double x = x0 + bar_w * static_cast<double>(j);
      if (!finite(v)) {
        s += text(x + bar_w / 2, f.py(0) - 3, "n/a", "class=\"na\" text-anchor=\"middle\" fill=\"#888888\"");
        continue;
      }
      const double y1 = f.py(std::max(v, 0.0)), y2 = f.py(std::min(v, 0.0));
      s += "<rect class=\"bar\" data-series=\"" + escape(series_labels[j]) + "\" data-group=\"" + escape(groups[g].label) +
           "\" data-value=\"" + num(v, 6) + "\" x=\"" + px(x + 1) + "\" y=\"" + px(y1) + "\" width=\"" +
           px(std::max(bar_w - 2, 1.0)) + "\" height=\"" + px(y2 - y1) + "\" fill=\"" + escape(colors[j]) + "\"/>\n";
      const double e = groups[g].errors.empty() ? NAN : groups[g].errors[j];
      if (finite(e) && e > 0) {
        const double cx = x + bar_w / 2, ya = f.py(v + e), yb = f.py(v - e);
        s += "<path class=\"error\" d=\"M" + px(cx) + "," + px(ya) + " L" + px(cx) + "," + px(yb) + " M" + px(cx - 4) +
             "," + px(ya) + " L" + px(cx + 4) + "," + px(ya) + " M" + px(cx - 4) + "," + px(yb) + " L" + px(cx + 4) + "," +
             px(yb) + "\" stroke=\"#222222\" fill=\"none\"/>\n";
      }
    }
  }
  if (f.py(0) > f.top() && f.py(0) < f.bottom())
    s += "<line x1=\"" + px(f.left()) + "\" y1=\"" + px(f.py(0)) + "\" x2=\"" + px(f.right()) + "\" y2=\"" +
         px(f.py(0)) + "\" stroke=\"#333333\"/>\n";
  s += "</g>\n";
  if (groups.empty())
    s += text((f.left() + f.right()) / 2, (f.top() + f.bottom()) / 2, "no data",
              "class=\"no-data\" text-anchor=\"middle\" fill=\"#888888\"");
  return s + "</svg>\n";
}

std::string phase_bars(const PlotSpec& spec, const std::vector<PhaseRow>& rows) {
  std::string s = open_svg(spec);
  // Row labels sit left of the bars, so the left margin follows the longest.
  double label_w = 0;
  for (const auto& r : rows) label_w = std::max(label_w, text_width(r.label));
  const double left = std::clamp(label_w + 12, Layout::kLeft, spec.width * 0.45);
  const double right = spec.width - Layout::kRight;
  const double bottom = spec.height - Layout::kBottom;
  const auto x_of = [&](double pct) { return left + pct / 100.0 * (right - left); };

  std::vector<LegendEntry> entries;
  for (const auto& r : rows)
    for (const auto& seg : r.segments)
      if (std::none_of(entries.begin(), entries.end(), [&](const LegendEntry& e) { return e.label == seg.name; }))
        entries.push_back({seg.name, seg.color, false, true});
  // The legend spans the whole width (not only the bars), so it rarely wraps.
  const double top = Layout::kTop + legend_shift(entries, 8, right);
  s += legend(entries, 8, right);

  s += "<g class=\"axes\">\n";
  for (int p = 0; p <= 100; p += 20) {
    s += "<line x1=\"" + px(x_of(p)) + "\" y1=\"" + px(top) + "\" x2=\"" + px(x_of(p)) + "\" y2=\"" + px(bottom + 4) +
         "\" stroke=\"#e3e3e3\"/>\n";
    s += text(x_of(p), bottom + 16, std::to_string(p), "class=\"tick-x\" text-anchor=\"middle\"");
  }
  s += text((left + right) / 2, bottom + 32, spec.x_label.empty() ? "% of gait cycle" : spec.x_label,
            "class=\"axis-label\" text-anchor=\"middle\"");
  s += "</g>\n<g class=\"data\">\n";
  const double row_h = rows.empty() ? 0 : std::min(30.0, (bottom - top) / static_cast<double>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const double y = top + row_h * static_cast<double>(i) + row_h * 0.15, h = row_h * 0.7;
    s += text(left - 6, y + h / 2 + 4, r.label, "class=\"row-label\" text-anchor=\"end\"");
    const bool complete = !r.segments.empty() && std::all_of(r.segments.begin(), r.segments.end(), [](const PhaseSegment& g) {
      return finite(g.pct) && g.pct >= 0;
    });
    if (!complete) {
      s += text(left + 6, y + h / 2 + 4, "no data", "class=\"no-data\" fill=\"#888888\"");
      continue;
    }
    double at = 0;
    for (const auto& seg : r.segments) {
      const double x0 = x_of(std::min(at, 100.0)), x1 = x_of(std::min(at + seg.pct, 100.0));
      s += "<rect class=\"phase\" data-row=\"" + escape(r.label) + "\" data-phase=\"" + escape(seg.name) +
           "\" data-value=\"" + num(seg.pct, 3) + "\" x=\"" + px(x0) + "\" y=\"" + px(y) + "\" width=\"" +
           px(x1 - x0) + "\" height=\"" + px(h) + "\" fill=\"" + escape(seg.color) + "\" stroke=\"#ffffff\"/>\n";
      if (x1 - x0 > 30)
        s += text((x0 + x1) / 2, y + h / 2 + 4, num(seg.pct, 1), "class=\"phase-value\" text-anchor=\"middle\" fill=\"#ffffff\"");
      at += seg.pct;
    }
  }
  s += "</g>\n";
  if (rows.empty())
    s += text((left + right) / 2, (top + bottom) / 2, "no data", "class=\"no-data\" text-anchor=\"middle\" fill=\"#888888\"");
  return s + "</svg>\n";
}

}  // namespace bws::report::svg
