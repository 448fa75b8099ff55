// The SVG plotting layer: number formatting, ticks, pixel mapping, escaping,
// NaN as gaps, determinism.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "report/svg.hpp"

using namespace bws::report::svg;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// The d attribute of the first <path class="line"> of the given series. (No
// std::regex: GCC 12 warns inside <regex> under -fsanitize, and warnings are errors.)
std::string path_of(const std::string& svg, const std::string& series) {
  const std::string head = "<path class=\"line\" data-series=\"" + series + "\" d=\"";
  const size_t b = svg.find(head);
  if (b == std::string::npos) return "";
  const size_t from = b + head.size();
  return svg.substr(from, svg.find('"', from) - from);
}
}  // namespace

TEST(SvgNum, FixedDecimalsNoNegativeZeroNoNan) {
  EXPECT_EQ(num(1.23456, 2), "1.23");
  EXPECT_EQ(num(2.5, 0), "2");    // printf rounds half to even
  EXPECT_EQ(num(-0.0001, 2), "0.00");
  EXPECT_EQ(num(-0.004, 1), "0.0");
  EXPECT_EQ(num(-1.5, 1), "-1.5");
  EXPECT_EQ(num(kNaN, 3), "n/a");
  EXPECT_EQ(num(INFINITY, 1), "n/a");
}

TEST(SvgEscape, AllFiveSpecialCharacters) {
  EXPECT_EQ(escape("a<b & c>\"d\" 'e'"), "a&lt;b &amp; c&gt;&quot;d&quot; &#39;e&#39;");
  EXPECT_EQ(escape("plain"), "plain");
}

// Labels come from sessions and scripts (a phase named by bws.phase), which
// can hold any bytes; the page stays well-formed XML and UTF-8.
TEST(SvgEscape, ControlCharactersAndBytesThatAreNotUtf8BecomeTheReplacementCharacter) {
  const std::string fffd = "\xEF\xBF\xBD";
  EXPECT_EQ(escape(std::string("a\0b", 3)), "a" + fffd + "b");
  EXPECT_EQ(escape("a\x01\x1F\x7F" "b"), "a" + fffd + fffd + fffd + "b");
  EXPECT_EQ(escape("tab\tlf\ncr\r"), "tab\tlf\ncr\r");
  EXPECT_EQ(escape("\xC2\x85"), fffd);                 // C1 control NEL
  EXPECT_EQ(escape("\xC2\xA0\xC3\xA9"), "\xC2\xA0\xC3\xA9");  // NBSP, e-acute: kept
  EXPECT_EQ(escape("\xE2\x82\xAC \xF0\x9F\x98\x80"), "\xE2\x82\xAC \xF0\x9F\x98\x80");  // euro sign, emoji
  EXPECT_EQ(escape("\xFF<"), fffd + "&lt;");             // not UTF-8, then escaped as usual
  EXPECT_EQ(escape("\xC3"), fffd);                      // cut short
  EXPECT_EQ(escape("\xC0\xAF"), fffd + fffd);           // overlong '/'
  EXPECT_EQ(escape("\xED\xA0\x80"), fffd + fffd + fffd);  // a UTF-16 surrogate
  EXPECT_EQ(escape("\xF4\x90\x80\x80"), fffd + fffd + fffd + fffd);  // above U+10FFFF
}

TEST(SvgTicks, NiceStepsCoverTheRange) {
  const Ticks t = nice_ticks(0.0, 100.0);
  EXPECT_DOUBLE_EQ(t.step, 20.0);
  EXPECT_EQ(t.values, (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(t.decimals, 0);

  const Ticks u = nice_ticks(-3.2, 41.7);  // raw step 8.98 -> 10
  EXPECT_DOUBLE_EQ(u.step, 10.0);
  EXPECT_DOUBLE_EQ(u.lo, -10.0);
  EXPECT_DOUBLE_EQ(u.hi, 50.0);
  EXPECT_EQ(u.values.size(), 7u);

  const Ticks v = nice_ticks(0.512, 0.548);  // raw 0.0072 -> 0.01
  EXPECT_NEAR(v.step, 0.01, 1e-15);
  EXPECT_NEAR(v.lo, 0.51, 1e-12);
  EXPECT_NEAR(v.hi, 0.55, 1e-12);
  EXPECT_EQ(v.decimals, 2);

  const Ticks w = nice_ticks(1.0, 3.0);  // raw 0.4 -> 0.5
  EXPECT_DOUBLE_EQ(w.step, 0.5);
  EXPECT_EQ(w.decimals, 1);
  EXPECT_EQ(w.values.size(), 5u);
}

TEST(SvgTicks, DegenerateRanges) {
  const Ticks one = nice_ticks(5.0, 5.0);  // one value: a range around it
  EXPECT_LT(one.lo, 5.0);
  EXPECT_GT(one.hi, 5.0);
  const Ticks zero = nice_ticks(0.0, 0.0);
  EXPECT_DOUBLE_EQ(zero.lo, -1.0);
  EXPECT_DOUBLE_EQ(zero.hi, 1.0);
  const Ticks bad = nice_ticks(kNaN, 3.0);
  EXPECT_DOUBLE_EQ(bad.lo, 0.0);
  EXPECT_DOUBLE_EQ(bad.hi, 1.0);
  const Ticks rev = nice_ticks(10.0, 0.0);
  EXPECT_DOUBLE_EQ(rev.lo, 0.0);
  EXPECT_DOUBLE_EQ(rev.hi, 10.0);
}

TEST(SvgFrame, MapsTheRangeToThePlotArea) {
  const Frame f(460, 300, nice_ticks(0, 100), nice_ticks(0, 10));
  EXPECT_DOUBLE_EQ(f.px(0), Layout::kLeft);
  EXPECT_DOUBLE_EQ(f.px(100), 460 - Layout::kRight);
  EXPECT_DOUBLE_EQ(f.px(50), (Layout::kLeft + 460 - Layout::kRight) / 2);
  EXPECT_DOUBLE_EQ(f.py(0), 300 - Layout::kBottom);  // y grows downwards
  EXPECT_DOUBLE_EQ(f.py(10), Layout::kTop);
}

TEST(SvgLinePlot, KnownPointsLandAtKnownPixels) {
  PlotSpec spec;
  spec.id = "p";
  spec.x_lo = 0;
  spec.x_hi = 100;
  spec.y_lo = 0;
  spec.y_hi = 10;
  const std::string s = line_plot(spec, {{"a", {0, 50, 100}, {0, 5, 10}, {}, "#000000", false}});
  // Plot area x 58..446, y 46..258 for 460 x 300.
  EXPECT_EQ(path_of(s, "a"), "M58.0,258.0 L252.0,152.0 L446.0,46.0");
  // Ticks 0..10 step 2 on y, 0..100 step 20 on x, labelled.
  EXPECT_EQ(count(s, "class=\"tick-y\""), 6);
  EXPECT_EQ(count(s, "class=\"tick-x\""), 6);
  EXPECT_THAT(s, HasSubstr(">100</text>"));
}

TEST(SvgLinePlot, BandIsMeanPlusMinusSd) {
  PlotSpec spec;
  spec.id = "b";
  spec.x_lo = 0;
  spec.x_hi = 100;
  spec.y_lo = 0;
  spec.y_hi = 10;
  const std::string s = line_plot(spec, {{"a", {0, 100}, {5, 5}, {1, 2}, "#000000", false}});
  // Upper edge left to right (6 at x=0, 7 at x=100), then the lower edge back (3, 4).
  const double y6 = 258 - 6 * 21.2, y7 = 258 - 7 * 21.2, y3 = 258 - 3 * 21.2, y4 = 258 - 4 * 21.2;
  const std::string expected = "points=\"58.0," + num(y6, 1) + " 446.0," + num(y7, 1) + " 446.0," + num(y3, 1) +
                               " 58.0," + num(y4, 1) + "\"";
  EXPECT_THAT(s, HasSubstr(expected));
}

TEST(SvgLinePlot, NanBreaksTheLineAndTheBandInsteadOfDrawingZero) {
  PlotSpec spec;
  spec.id = "n";
  spec.x_lo = 0;
  spec.x_hi = 4;
  spec.y_lo = 0;
  spec.y_hi = 10;
  const std::string s = line_plot(spec, {{"a", {0, 1, 2, 3, 4}, {5, 5, kNaN, 5, 5}, {1, 1, 1, 1, 1}, "#000000", false}});
  const std::string d = path_of(s, "a");
  EXPECT_EQ(count(d, "M"), 2) << d;  // two pieces
  EXPECT_THAT(d, Not(HasSubstr(",258.0")));  // nothing at y = 0
  EXPECT_EQ(count(s, "<polygon class=\"band\""), 2);
  EXPECT_THAT(s, Not(HasSubstr("NaN")));
  EXPECT_THAT(s, Not(HasSubstr("nan")));
}

TEST(SvgLinePlot, IsolatedPointGetsAMarker) {
  PlotSpec spec;
  spec.id = "i";
  const std::string s = line_plot(spec, {{"a", {0, 1, 2}, {kNaN, 3, kNaN}, {}, "#000000", false}});
  EXPECT_EQ(count(s, "<circle class=\"point\""), 1);
}

TEST(SvgLinePlot, AllMissingSaysNoData) {
  PlotSpec spec;
  spec.id = "e";
  const std::string s = line_plot(spec, {{"a", {0, 1}, {kNaN, kNaN}, {}, "#000000", false}});
  EXPECT_THAT(s, HasSubstr(">no data</text>"));
  EXPECT_THAT(s, Not(HasSubstr("<path class=\"line\"")));
}

TEST(SvgLinePlot, EscapesLabelsEverywhere) {
  PlotSpec spec;
  spec.id = "x\"<";
  spec.title = "A <b> & \"c\"";
  spec.x_label = "x & y";
  spec.y_label = "<y>";
  const std::string s = line_plot(spec, {{"s<1>&\"", {0, 1}, {0, 1}, {}, "#000000", false}});
  EXPECT_THAT(s, HasSubstr("id=\"x&quot;&lt;\""));
  EXPECT_THAT(s, HasSubstr(">A &lt;b&gt; &amp; &quot;c&quot;</text>"));
  EXPECT_THAT(s, HasSubstr(">x &amp; y</text>"));
  EXPECT_THAT(s, HasSubstr(">&lt;y&gt;</text>"));
  EXPECT_THAT(s, HasSubstr(">s&lt;1&gt;&amp;&quot;</text>"));  // legend
  EXPECT_THAT(s, Not(HasSubstr("<b>")));
}

TEST(SvgLinePlot, MismatchedSeriesIsAnError) {
  PlotSpec spec;
  spec.id = "bad";
  try {
    line_plot(spec, {{"s", {0, 1, 2}, {0, 1}, {}, "#000000", false}});
    FAIL() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("svg plot 'bad': series 's' has 3 x, 2 y and 0 sd values"));
  }
}

TEST(SvgLinePlot, SameInputSameBytes) {
  PlotSpec spec;
  spec.id = "d";
  std::vector<double> x, y, sd;
  for (int i = 0; i < 100; ++i) {
    x.push_back(i);
    y.push_back(std::sin(i * 0.1) * 17.3);
    sd.push_back(1.0 + 0.01 * i);
  }
  const std::vector<Series> series = {{"s", x, y, sd, "#123456", true}};
  EXPECT_EQ(line_plot(spec, series), line_plot(spec, series));
  EXPECT_EQ(time_series(spec, series), time_series(spec, series));
  EXPECT_THAT(time_series(spec, series), HasSubstr(">session time [s]</text>"));
}

TEST(SvgBarChart, BarsFromZeroWithErrorsAndNa) {
  PlotSpec spec;
  spec.id = "bars";
  spec.width = 300;
  spec.height = 200;
  const std::string s = bar_chart(spec, {"mean"}, {"#ff0000"}, {{"constant", {8.0}, {2.0}}, {"vcha", {kNaN}, {}}});
  EXPECT_EQ(count(s, "<rect class=\"bar\""), 1);
  EXPECT_THAT(s, HasSubstr("data-group=\"constant\" data-value=\"8.000000\""));
  EXPECT_EQ(count(s, "<path class=\"error\""), 1);
  EXPECT_THAT(s, HasSubstr(">n/a</text>"));
  // y range 0..10 (8 + 2): bar top at y = 8 of 10 in the plot area 46..158.
  const double top = 158 - 0.8 * (158 - 46);
  EXPECT_THAT(s, HasSubstr("y=\"" + num(top, 1) + "\""));
  EXPECT_THAT(s, HasSubstr(">constant</text>"));
}

TEST(SvgBarChart, WrongValueCountIsAnError) {
  PlotSpec spec;
  spec.id = "b2";
  try {
    bar_chart(spec, {"a", "b"}, {"#000", "#111"}, {{"g1", {1.0}, {}}});
    FAIL() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("svg bar chart 'b2': group 'g1' has 1 values and 0 errors for 2 series"));
  }
}

TEST(SvgPhaseBars, SegmentsEndToEndOverTheCycle) {
  PlotSpec spec;
  spec.id = "ph";
  spec.width = 400;
  spec.height = 160;
  const std::string s = phase_bars(spec, {{"paretic", {{"stance", 60, "#00f"}, {"swing", 40, "#f80"}}},
                                          {"missing", {{"stance", kNaN, "#00f"}, {"swing", 40, "#f80"}}}});
  EXPECT_EQ(count(s, "<rect class=\"phase\""), 2);
  EXPECT_THAT(s, HasSubstr("data-phase=\"stance\" data-value=\"60.000\" x=\"58.0\""));
  // Swing starts at 60 % of the bar: 58 + 0.6 (386 - 58).
  EXPECT_THAT(s, HasSubstr("data-phase=\"swing\" data-value=\"40.000\" x=\"" + num(58 + 0.6 * 328, 1) + "\""));
  EXPECT_THAT(s, HasSubstr(">no data</text>"));
  EXPECT_EQ(count(s, "class=\"legend-label\""), 2);  // stance and swing once each
}

TEST(SvgLinePlot, WrappedLegendMovesThePlotAreaDown) {
  PlotSpec spec;
  spec.id = "w";
  spec.width = 300;
  spec.y_lo = 0;
  spec.y_hi = 1;
  std::vector<Series> many;
  for (int i = 0; i < 4; ++i) many.push_back({"a long series label " + std::to_string(i), {0, 1}, {1, 1}, {}, "#000000", false});
  const std::string s = line_plot(spec, many);
  // 4 entries of ~160 px do not fit in 228 px: 4 rows, the plot area starts 3 x 12 px lower.
  EXPECT_THAT(s, HasSubstr("M58.0,82.0 L286.0,82.0"));
  EXPECT_EQ(count(s, "class=\"legend-label\""), 4);
}
