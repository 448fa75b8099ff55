#include "report/html.hpp"

#include <cmath>

#include "report/svg.hpp"

namespace bws::report::html {

using svg::escape;
using svg::num;

namespace {
// Print-friendly, no web fonts: the page must look the same offline.
const char* kStyle = R"(
body { font-family: sans-serif; font-size: 14px; color: #222; margin: 24px auto; max-width: 1180px; padding: 0 16px; }
h1 { font-size: 22px; margin-bottom: 4px; }
h2 { font-size: 18px; border-bottom: 1px solid #ccc; padding-bottom: 4px; margin-top: 32px; }
h3 { font-size: 15px; margin: 18px 0 6px; }
table { border-collapse: collapse; margin: 8px 0 16px; }
th, td { border: 1px solid #d0d0d0; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
dl.header { display: grid; grid-template-columns: max-content auto; gap: 2px 16px; }
dl.header dt { font-weight: bold; }
dl.header dd { margin: 0; }
.figures { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; border: 1px solid #e0e0e0; padding: 4px; }
figcaption { font-size: 12px; color: #555; max-width: 460px; padding: 2px 4px; }
.issues li { color: #8a4b00; }
.muted { color: #777; }
)";
}  // namespace

std::string page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(title) +
         "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n" + body + "</body>\n</html>\n";
}

std::string mean_sd(const analysis::MeanSd& v, int decimals) {
  if (!std::isfinite(v.mean)) return "n/a";
  std::string s = num(v.mean, decimals);
  if (std::isfinite(v.sd)) s += " \u00b1 " + num(v.sd, decimals);
  return s + " (n=" + std::to_string(v.n) + ")";
}

std::string metric_cell(const analysis::MeanSd& v, int decimals, const std::string& metric, const std::string& side,
                        const std::string& condition) {
  // Nine decimals: enough to compare with the analysis file; empty when missing.
  const auto full = [](double x) { return std::isfinite(x) ? num(x, 9) : std::string(); };
  return "<td class=\"num metric\" data-condition=\"" + escape(condition) + "\" data-metric=\"" + escape(metric) +
         "\" data-side=\"" + escape(side) + "\" data-mean=\"" + full(v.mean) + "\" data-sd=\"" + full(v.sd) +
         "\" data-n=\"" + std::to_string(v.n) + "\">" + escape(mean_sd(v, decimals)) + "</td>";
}

std::string value_cell(double v, int decimals, const std::string& metric, const std::string& side,
                       const std::string& condition) {
  return "<td class=\"num metric\" data-condition=\"" + escape(condition) + "\" data-metric=\"" + escape(metric) +
         "\" data-side=\"" + escape(side) + "\" data-mean=\"" + (std::isfinite(v) ? num(v, 9) : std::string()) +
         "\" data-sd=\"\" data-n=\"\">" + num(v, decimals) + "</td>";
}

std::string figure(const std::string& svg, const std::string& caption) {
  return "<figure>\n" + svg + "<figcaption>" + escape(caption) + "</figcaption>\n</figure>\n";
}

}  // namespace bws::report::html
