#pragma once
// A small SVG plotting layer for the HTML reports (docs/report.md).
//
// Inputs : data series (NaN = missing), plot specs (id, title, axis labels,
//          size in px).
// Outputs: one self-contained <svg> element per call (no scripts, no external
//          fonts or stylesheets; colours inline), so a report is one file.
// Errors : bws::Error for inconsistent input (x/y/sd of different lengths, a
//          bar group with the wrong number of values, a non-positive size),
//          naming the plot id and the sizes.
//
// Determinism: every number goes through num() (fixed decimals, "-0" written
// as "0"), so the same data gives the same bytes on every run and machine.
// NaN never becomes a zero: a line or band is broken into separate pieces at
// a missing point, a missing bar is drawn as "n/a".

#include <string>
#include <string_view>
#include <vector>

namespace bws::report::svg {

// Text escaped for XML/HTML content and attribute values: & < > " '; bytes
// that are not UTF-8 and control characters other than tab, LF and CR become
// U+FFFD.
std::string escape(std::string_view text);

// Fixed-point formatting with `decimals` digits; "-0.00" becomes "0.00";
// NaN and infinities become "n/a" (callers that draw skip non-finite values).
std::string num(double value, int decimals);

// Axis ticks at 1, 2 or 5 x 10^k steps covering [lo, hi] with about `target`
// intervals; lo/hi are widened to whole steps. decimals: enough to tell the
// ticks apart (0 for a step of 5, 1 for 0.5, ...).
struct Ticks {
  double lo = 0.0, hi = 1.0, step = 0.2;
  std::vector<double> values;
  int decimals = 1;
};
// lo == hi (one value) opens a range around it; non-finite bounds give [0, 1].
Ticks nice_ticks(double lo, double hi, int target = 5);

// Plot area inside the SVG: fixed margins leave room for the title, legend,
// tick labels and axis labels.
struct Layout {
  static constexpr double kLeft = 58.0, kRight = 14.0, kTop = 46.0, kBottom = 42.0;
};

// Data -> pixel mapping of one plot (y grows downwards in SVG).
class Frame {
 public:
  // top: the plot area's upper edge; below Layout::kTop when the legend wraps.
  Frame(double width, double height, const Ticks& x, const Ticks& y, double top = Layout::kTop);
  double px(double x) const;
  double py(double y) const;
  double left() const { return Layout::kLeft; }
  double right() const { return width_ - Layout::kRight; }
  double top() const { return top_; }
  double bottom() const { return height_ - Layout::kBottom; }
  const Ticks& x_ticks() const { return x_; }
  const Ticks& y_ticks() const { return y_; }

 private:
  double width_, height_, top_;
  Ticks x_, y_;
};

struct Series {
  std::string label;       // legend text
  std::vector<double> x, y;
  std::vector<double> sd;  // empty: no band; else one per point, band = y ± sd
  std::string color = "#1f77b4";
  bool dashed = false;
};

struct PlotSpec {
  std::string id;       // element id, unique in the page
  std::string kind;     // data-kind attribute (what the figure shows), for tests and styling
  std::string title, x_label, y_label;
  int width = 460, height = 300;
  // Fixed axis ranges; when lo >= hi the range comes from the data (finite values only).
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;
};

// Lines (and mean ± SD bands) of several series on shared axes, with ticks,
// axis labels and a legend. A plot without any finite point says "no data".
std::string line_plot(const PlotSpec& spec, const std::vector<Series>& series);

// A line plot over session time: x label "session time [s]" unless given,
// thinner lines and no point markers, for long traces.
std::string time_series(const PlotSpec& spec, const std::vector<Series>& series);

// Grouped bars: one group per category (x), one bar per series in each group,
// with optional error bars (± error). The y axis always includes 0.
struct BarGroup {
  std::string label;
  std::vector<double> values;  // one per series; NaN = no bar ("n/a")
  std::vector<double> errors;  // empty or one per series; NaN = no error bar
};
std::string bar_chart(const PlotSpec& spec, const std::vector<std::string>& series_labels,
                      const std::vector<std::string>& colors, const std::vector<BarGroup>& groups);

// Horizontal stacked bars over 0..100 % of the gait cycle (the paper's Fig. 7):
// one row per label, segments laid end to end (e.g. loading response, single
// support, pre-swing, swing). A row with a NaN segment is drawn as "no data".
struct PhaseSegment {
  std::string name;   // legend entry; segments with the same name share a colour
  double pct = 0.0;   // share of the cycle [%]
  std::string color;
};
struct PhaseRow {
  std::string label;
  std::vector<PhaseSegment> segments;
};
std::string phase_bars(const PlotSpec& spec, const std::vector<PhaseRow>& rows);

}  // namespace bws::report::svg
