#pragma once
// The page shell and table cells shared by the session and comparison reports.
// Everything inline (CSS in <style>, figures as <svg>): one file that opens
// anywhere, offline, without scripts.

#include <string>

#include "analysis/session_analysis.hpp"

namespace bws::report::html {

// A complete HTML5 document: <title>, inline stylesheet, body.
std::string page(const std::string& title, const std::string& body);

// "12.3 ± 1.2 (n=20)"; "12.3 (n=1)" without an SD; "n/a" without a mean.
std::string mean_sd(const analysis::MeanSd& v, int decimals);

// <td> of one metric with its full-precision value in data-* attributes, so a
// test (or a scraper) reads the number the text was rounded from.
std::string metric_cell(const analysis::MeanSd& v, int decimals, const std::string& metric, const std::string& side,
                        const std::string& condition);

// The same for a single number (a maximum, a count): the value alone, no SD or n.
std::string value_cell(double v, int decimals, const std::string& metric, const std::string& side,
                       const std::string& condition);

// A <figure> wrapping one SVG with a caption.
std::string figure(const std::string& svg, const std::string& caption);

}  // namespace bws::report::html
