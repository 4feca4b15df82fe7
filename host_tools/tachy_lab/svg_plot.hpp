// SPDX-License-Identifier: Apache-2.0
// A small line-plot writer for tachy-lab's figures: panels of series on
// linear or logarithmic axes, rendered to one self-contained SVG document
// (no gnuplot on the build machines, and an SVG diff is reviewable). Pure:
// returns the document as a string; the caller writes the file.
#pragma once

#include <string>
#include <vector>

namespace tachy::lab {

struct PlotSeries {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;  ///< same length as x; non-finite (or ≤ 0 on a log axis) points are skipped
  bool dashed = false;
  bool markers = false;  ///< draw a marker at each point instead of a line
  int color = 0;         ///< index into the palette (wraps)
};

struct PlotPanel {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  std::vector<PlotSeries> series;
};

/// Panels laid out left to right, `columns` per row, under one title.
/// Throws std::invalid_argument when columns < 1 or a series' x and y differ in length.
std::string render_svg(const std::string& title, const std::vector<PlotPanel>& panels, int columns);

}  // namespace tachy::lab
