// SPDX-License-Identifier: Apache-2.0
// Box-and-whisker plots like thesis fig. 5.10 as a self-contained SVG (no
// gnuplot on the build machines): Tukey boxes (geometry::box_plot) on a
// logarithmic axis, one panel per group. Pure: returns the document.
#pragma once

#include <string>
#include <vector>

namespace tachy::lab {

struct BoxGroup {
  std::string title;
  std::vector<std::string> labels;          ///< one per box
  std::vector<std::vector<double>> values;  ///< one sample per box (values ≤ 0 are clamped to the axis floor)
  std::vector<bool> highlight;              ///< drawn in red (the thesis marks its reference method so)
};

/// Panels `columns` per row. Throws std::invalid_argument when columns < 1
/// or a group's labels and values differ in length.
std::string render_box_plot_svg(const std::string& title, const std::vector<BoxGroup>& groups, int columns);

}  // namespace tachy::lab
