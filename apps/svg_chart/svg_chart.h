#pragma once
// A small dependency-free SVG line-chart writer (log or linear axes,
// several panels, shaded x-ranges), for the charts the CLI writes.

#include <string>
#include <utility>
#include <vector>

namespace flexcrank::chart {

struct Series {
  std::string label;
  std::vector<double> x, y;  ///< points with y <= 0 are gaps on a log axis
  /// Colour and marker: style k (< 0: the series' place in its panel). Give
  /// the same style to the same quantity in several panels.
  int style = -1;
};

struct Panel {
  std::string title, xlabel, ylabel;
  bool logx = true, logy = true;
  std::vector<Series> series;
  /// x-ranges shaded grey (e.g. unstable), with the legend text.
  std::vector<std::pair<double, double>> shaded;
  std::string shaded_label = "unstable";
};

/// A stability map panel: rows (e.g. lambda values) against log-spaced x
/// (crank speed); cell (row, i) is unstable[row][i].
struct MapPanel {
  std::string title, xlabel, ylabel;
  std::vector<double> x;                    ///< cell centres, ascending, > 0
  std::vector<std::string> rows;            ///< row labels, bottom to top
  std::vector<std::vector<bool>> unstable;  ///< [row][i]
};
std::string svg_map(const std::string& title, const std::vector<MapPanel>& panels, int columns,
                    const std::string& footnote);

/// The panels on a grid of `columns`, with a title and a footnote line.
std::string svg_chart(const std::string& title, const std::vector<Panel>& panels, int columns,
                      const std::string& footnote);

/// One frame of the mechanism: crank pin A, the rod's node positions from A
/// to B (already exaggerated), all in metres.
struct MechanismFrame {
  double Ax = 0, Ay = 0;
  std::vector<std::pair<double, double>> nodes;
};
/// An animated SVG (SMIL, plays in browsers) of the frames over `seconds`,
/// looping: crank (O to A), deformed rod with its nodes, and a block at the
/// last node (the slider; with slider = false, a tip mass drawn as a disc).
std::string svg_mechanism_animation(const std::string& title, const std::vector<MechanismFrame>& frames, double seconds,
                                    const std::string& footnote, bool slider = true);

}  // namespace flexcrank::chart
