// SPDX-License-Identifier: Apache-2.0
#include "support_mcs_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tachy/geometry/statistics.hpp"

namespace tachy::lab {
namespace {

constexpr double kPanelW = 420, kPanelH = 300, kLeft = 60, kBottom = 90, kTop = 30, kRight = 10;
constexpr double kFloor = 1e-7;  // axis floor, metres: noise-free errors below it sit on the axis

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string render_box_plot_svg(const std::string& title, const std::vector<BoxGroup>& groups, int columns) {
  if (columns < 1) throw std::invalid_argument("render_box_plot_svg: columns must be >= 1");
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& g : groups) {
    if (g.labels.size() != g.values.size()) throw std::invalid_argument("render_box_plot_svg: labels/values differ");
    for (const auto& v : g.values)
      for (const double x : v) {
        if (!std::isfinite(x)) continue;
        lo = std::min(lo, std::max(x, kFloor));
        hi = std::max(hi, std::max(x, kFloor));
      }
  }
  if (!(hi > 0.0)) lo = 1e-4, hi = 1e-2;
  const double log_lo = std::floor(std::log10(lo)), log_hi = std::ceil(std::log10(hi));
  const double span = std::max(1.0, log_hi - log_lo);
  const int rows = static_cast<int>((groups.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns));
  const double width = kPanelW * columns, height = kPanelH * rows + 40;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">{3}</text>\n",
      width, height, width / 2, escape(title));
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const auto& g = groups[gi];
    const double ox = kPanelW * static_cast<double>(gi % static_cast<std::size_t>(columns));
    const double oy = 40 + kPanelH * static_cast<double>(gi / static_cast<std::size_t>(columns));
    const double x0 = ox + kLeft, x1 = ox + kPanelW - kRight, y0 = oy + kTop, y1 = oy + kPanelH - kBottom;
    const auto y_of = [&](double v) {
      const double l = std::log10(std::max(v, kFloor));
      return y1 - (l - log_lo) / span * (y1 - y0);
    };
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\">{}</text>\n", (x0 + x1) / 2,
                       oy + 18, escape(g.title));
    svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", x0, y0,
                       x1 - x0, y1 - y0);
    for (double e = log_lo; e <= log_hi + 1e-9; e += 1.0) {
      const double y = y_of(std::pow(10.0, e));
      svg += fmt::format("<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>\n", x0, y, x1, y);
      svg += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">1e{}</text>\n", x0 - 4, y + 4,
                         static_cast<int>(e));
    }
    const double slot = (x1 - x0) / static_cast<double>(std::max<std::size_t>(1, g.labels.size()));
    for (std::size_t b = 0; b < g.labels.size(); ++b) {
      const double cx = x0 + slot * (static_cast<double>(b) + 0.5);
      const char* color = b < g.highlight.size() && g.highlight[b] ? "#d62728" : "#1f4e9c";
      svg += fmt::format(
          "<text transform=\"translate({:.1f},{:.1f}) rotate(-45)\" text-anchor=\"end\">{}</text>\n", cx + 3, y1 + 12,
          escape(g.labels[b]));
      auto stats = geometry::box_plot(g.values[b]);
      if (!stats) continue;
      const double w = slot * 0.3;
      const double yq1 = y_of(stats->q1), yq3 = y_of(stats->q3), ym = y_of(stats->median);
      svg += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\"/>\n"
          "<line x1=\"{0:.1f}\" y1=\"{4:.1f}\" x2=\"{0:.1f}\" y2=\"{5:.1f}\" stroke=\"{3}\"/>\n",
          cx, y_of(stats->upper_whisker), yq3, color, yq1, y_of(stats->lower_whisker));
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"{}\"/>\n", cx - w,
          yq3, 2 * w, std::max(0.5, yq1 - yq3), color);
      svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"2\"/>\n",
                         cx - w, ym, cx + w, ym, color);
      for (const auto i : stats->outlier_indices) {
        svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" fill=\"{}\">+</text>\n", cx,
                           y_of(g.values[b][i]) + 4, color);
      }
    }
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace tachy::lab
