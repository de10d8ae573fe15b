#pragma once
// A small dependency-free SVG line-chart writer (log or linear axes,
// several panels, shaded x-ranges), for the charts the CLI writes.

#include <string>
#include <utility>
#include <vector>

namespace flexcrank::cli {

struct Series {
  std::string label;
  std::vector<double> x, y;  ///< points with y <= 0 are gaps on a log axis
};

struct Panel {
  std::string title, xlabel, ylabel;
  bool logx = true, logy = true;
  std::vector<Series> series;
  /// x-ranges shaded grey (e.g. unstable), with the legend text.
  std::vector<std::pair<double, double>> shaded;
  std::string shaded_label = "unstable";
};

/// The panels on a grid of `columns`, with a title and a footnote line.
std::string svg_chart(const std::string& title, const std::vector<Panel>& panels, int columns,
                      const std::string& footnote);

}  // namespace flexcrank::cli
