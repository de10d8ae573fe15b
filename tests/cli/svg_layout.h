#pragma once
// Reads an SVG the tool wrote as a person would look at it: every text box
// (its extent estimated from the font size and the anchor) must lie inside
// the canvas, no tick label may read "-0", and no legend box may cover a
// point or a segment of a data curve. Used on every chart the CLI writes.
#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

namespace flexcrank::testing {

struct Box {
  double x0, y0, x1, y1;
  bool contains(double x, double y) const { return x > x0 && x < x1 && y > y0 && y < y1; }
};

inline double attribute(const std::string& tag, const std::string& name, double fallback) {
  const std::regex re("\\s" + name + "=\"([-0-9.eE+]+)\"");
  std::smatch m;
  return std::regex_search(tag, m, re) ? std::stod(m[1]) : fallback;
}

// What is wrong with the layout (empty: nothing). Character width 0.62 of
// the font size: the writer's own estimate, generous for sans-serif.
inline std::vector<std::string> layout_problems(const std::string& svg) {
  std::vector<std::string> problems;
  std::smatch m;
  if (!std::regex_search(svg, m, std::regex("<svg[^>]*>"))) return {"no <svg> element"};
  const std::string root = m[0];
  const double W = attribute(root, "width", 0), H = attribute(root, "height", 0),
               base = attribute(root, "font-size", 16);
  const std::regex text_re("<text([^>]*)>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text_re); it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[1], content = (*it)[2];
    if (content == "-0") problems.push_back("a tick label reads -0");
    const double font = attribute(attrs, "font-size", base);
    std::string plain = std::regex_replace(content, std::regex("&[a-z]+;"), "x");
    const double w = 0.62 * font * static_cast<double>(plain.size());
    double x = attribute(attrs, "x", 0), y = attribute(attrs, "y", 0);
    std::smatch t;
    const bool rotated =
        std::regex_search(attrs, t, std::regex("translate\\(([-0-9.eE+]+),([-0-9.eE+]+)\\) rotate\\(-90\\)"));
    if (rotated) {
      x = std::stod(t[1]);
      y = std::stod(t[2]);
    }
    const std::string anchor = attrs.find("text-anchor=\"middle\"") != std::string::npos ? "middle"
                               : attrs.find("text-anchor=\"end\"") != std::string::npos  ? "end"
                                                                                         : "start";
    const double a = anchor == "start" ? 0 : anchor == "middle" ? -w / 2 : -w, b = a + w;
    Box box = rotated ? Box{x - font, y - b, x + 0.25 * font, y - a} : Box{x + a, y - font, x + b, y + 0.25 * font};
    if (box.x0 < -0.5 || box.y0 < -0.5 || box.x1 > W + 0.5 || box.y1 > H + 0.5) {
      problems.push_back("text outside the canvas: '" + content + "'");
    }
  }
  std::vector<Box> legends;
  const std::regex legend_re("<rect class=\"legend\"([^>]*)/>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), legend_re); it != std::sregex_iterator(); ++it) {
    const std::string attrs = (*it)[1];
    const double x = attribute(attrs, "x", 0), y = attribute(attrs, "y", 0);
    legends.push_back({x, y, x + attribute(attrs, "width", 0), y + attribute(attrs, "height", 0)});
  }
  const std::regex path_re("<path class=\"data\" d=\"([^\"]*)\"");
  const std::regex point_re("([ML]) ?([-0-9.eE+]+) ([-0-9.eE+]+)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), path_re); it != std::sregex_iterator(); ++it) {
    const std::string d = (*it)[1];
    double px = NAN, py = NAN;
    for (auto p = std::sregex_iterator(d.begin(), d.end(), point_re); p != std::sregex_iterator(); ++p) {
      const double x = std::stod((*p)[2]), y = std::stod((*p)[3]);
      const bool line_to = (*p)[1] == "L";
      for (const Box& l : legends) {
        // The point, and 16 points along the segment from the last one.
        bool hit = l.contains(x, y);
        for (int k = 1; line_to && k < 16 && !hit; ++k)
          hit = l.contains(px + (x - px) * k / 16, py + (y - py) * k / 16);
        if (hit) problems.push_back("a legend box covers a data curve");
      }
      px = x;
      py = y;
    }
  }
  return problems;
}

}  // namespace flexcrank::testing
