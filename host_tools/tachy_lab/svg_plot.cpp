// SPDX-License-Identifier: Apache-2.0
#include "svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tachy::lab {

namespace {

constexpr double kPanelWidth = 440.0;
constexpr double kPanelHeight = 330.0;
constexpr double kLeft = 70.0;   // room for the y tick labels
constexpr double kRight = 12.0;
constexpr double kTop = 28.0;    // room for the panel title
constexpr double kBottom = 46.0; // room for the x tick labels and the axis label
constexpr double kTitleHeight = 34.0;

constexpr std::array<const char*, 8> kPalette = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                 "#9467bd", "#8c564b", "#17becf", "#7f7f7f"};

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// One axis: data range, mapped to [pixel_lo, pixel_hi].
struct Axis {
  bool log = false;
  double lo = 0.0;  // in axis units (log10 of the value on a log axis)
  double hi = 1.0;

  double to_axis(double v) const { return log ? std::log10(v) : v; }
  bool usable(double v) const { return std::isfinite(v) && (!log || v > 0.0); }
};

Axis make_axis(bool log, const std::vector<const std::vector<double>*>& values) {
  Axis axis;
  axis.log = log;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto* list : values) {
    for (double v : *list) {
      if (!axis.usable(v)) continue;
      lo = std::min(lo, axis.to_axis(v));
      hi = std::max(hi, axis.to_axis(v));
    }
  }
  if (!std::isfinite(lo)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (log) {
    lo = std::floor(lo);
    hi = std::ceil(hi);
    if (hi <= lo) hi = lo + 1.0;
  } else {
    if (hi <= lo) {
      lo -= 0.5;
      hi += 0.5;
    }
    const double pad = 0.04 * (hi - lo);
    lo -= pad;
    hi += pad;
  }
  axis.lo = lo;
  axis.hi = hi;
  return axis;
}

/// Tick positions in axis units: decades on a log axis (thinned to at most
/// 8), else about 5 round steps.
std::vector<double> ticks(const Axis& axis) {
  std::vector<double> out;
  if (axis.log) {
    const int span = static_cast<int>(axis.hi - axis.lo);
    const int step = std::max(1, (span + 7) / 8);
    for (double e = axis.lo; e <= axis.hi + 1e-9; e += step) out.push_back(e);
    return out;
  }
  const double raw = (axis.hi - axis.lo) / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  for (double v = std::ceil(axis.lo / step) * step; v <= axis.hi + 1e-12 * step; v += step) out.push_back(v);
  return out;
}

std::string tick_label(const Axis& axis, double v) {
  if (axis.log) return fmt::format("1e{}", static_cast<int>(std::lround(v)));
  if (std::fabs(v) < 1e-12) return "0";
  return fmt::format("{:.3g}", v);
}

void render_panel(std::string& svg, const PlotPanel& panel, double x0, double y0) {
  std::vector<const std::vector<double>*> xs;
  std::vector<const std::vector<double>*> ys;
  for (const auto& s : panel.series) {
    if (s.x.size() != s.y.size()) throw std::invalid_argument("render_svg: series '" + s.label + "': x and y differ in length");
    xs.push_back(&s.x);
    ys.push_back(&s.y);
  }
  const Axis ax = make_axis(panel.log_x, xs);
  const Axis ay = make_axis(panel.log_y, ys);
  const double px_lo = x0 + kLeft;
  const double px_hi = x0 + kPanelWidth - kRight;
  const double py_lo = y0 + kPanelHeight - kBottom;  // bottom of the plot area
  const double py_hi = y0 + kTop;
  auto px = [&](double v) { return px_lo + (ax.to_axis(v) - ax.lo) / (ax.hi - ax.lo) * (px_hi - px_lo); };
  auto py = [&](double v) { return py_lo - (ay.to_axis(v) - ay.lo) / (ay.hi - ay.lo) * (py_lo - py_hi); };

  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"13\" text-anchor=\"middle\" font-weight=\"bold\">{}</text>\n",
                     0.5 * (px_lo + px_hi), y0 + 17.0, escape(panel.title));
  svg += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"#000\"/>\n",
                     px_lo, py_hi, px_hi - px_lo, py_lo - py_hi);
  for (double t : ticks(ax)) {
    const double x = px_lo + (t - ax.lo) / (ax.hi - ax.lo) * (px_hi - px_lo);
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>\n", x, py_lo, py_hi);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n", x,
                       py_lo + 14.0, tick_label(ax, t));
  }
  for (double t : ticks(ay)) {
    const double y = py_lo - (t - ay.lo) / (ay.hi - ay.lo) * (py_lo - py_hi);
    svg += fmt::format("<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"#ddd\"/>\n", y, px_lo, px_hi);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n", px_lo - 4.0,
                       y + 4.0, tick_label(ay, t));
  }
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"12\" text-anchor=\"middle\">{}</text>\n",
                     0.5 * (px_lo + px_hi), py_lo + 32.0, escape(panel.x_label));
  svg += fmt::format("<text x=\"{0:.1f}\" y=\"{1:.1f}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 {0:.1f} {1:.1f})\">{2}</text>\n",
                     x0 + 14.0, 0.5 * (py_lo + py_hi), escape(panel.y_label));

  int legend_row = 0;
  for (const auto& s : panel.series) {
    const char* color = kPalette[static_cast<std::size_t>(s.color) % kPalette.size()];
    std::string points;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!ax.usable(s.x[i]) || !ay.usable(s.y[i])) continue;
      if (s.markers) {
        svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.6\" fill=\"{}\"/>\n", px(s.x[i]), py(s.y[i]), color);
      } else {
        points += fmt::format("{:.1f},{:.1f} ", px(s.x[i]), py(s.y[i]));
      }
    }
    if (!s.markers && !points.empty()) {
      svg += fmt::format("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\"{} points=\"{}\"/>\n", color,
                         s.dashed ? " stroke-dasharray=\"5,3\"" : "", points);
    }
    if (s.label.empty()) continue;
    const double ly = py_hi + 12.0 + 13.0 * legend_row++;
    const double lx = px_lo + 8.0;
    if (s.markers) {
      svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.6\" fill=\"{}\"/>\n", lx + 9.0, ly - 4.0, color);
    } else {
      svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"1.6\"{}/>\n",
                         lx, ly - 4.0, lx + 18.0, ly - 4.0, color, s.dashed ? " stroke-dasharray=\"5,3\"" : "");
    }
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"10\">{}</text>\n", lx + 22.0, ly, escape(s.label));
  }
}

}  // namespace

std::string render_svg(const std::string& title, const std::vector<PlotPanel>& panels, int columns) {
  if (columns < 1) throw std::invalid_argument("render_svg: columns must be >= 1");
  const int count = static_cast<int>(panels.size());
  const int cols = std::max(1, std::min(columns, count));
  const int rows = (count + cols - 1) / cols;
  const double width = cols * kPanelWidth;
  const double height = kTitleHeight + std::max(rows, 1) * kPanelHeight;
  std::string svg = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n"
      "<text x=\"{2:.1f}\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">{3}</text>\n",
      width, height, 0.5 * width, escape(title));
  for (int i = 0; i < count; ++i) {
    render_panel(svg, panels[static_cast<std::size_t>(i)], (i % cols) * kPanelWidth,
                 kTitleHeight + (i / cols) * kPanelHeight);
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace tachy::lab
