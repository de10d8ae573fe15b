#pragma once
// Reads an SVG the tool wrote as a person would look at it: every text box
// (its extent estimated from the font size and the anchor) must lie inside
// the canvas, no tick label may read "-0", and no legend box may cover a
// point or a segment of a data curve. Used on every chart the CLI writes.
// (Plain string scanning: GCC 12 warns inside std::regex under the
// sanitizers, and the writer's output is regular.)
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace flexcrank::testing {

struct Box {
  double x0, y0, x1, y1;
  bool contains(double x, double y) const { return x > x0 && x < x1 && y > y0 && y < y1; }
};

/// The value of ` name="..."` in a tag (fallback: absent or not a number).
inline double attribute(const std::string& tag, const std::string& name, double fallback) {
  const size_t at = tag.find(" " + name + "=\"");
  if (at == std::string::npos) return fallback;
  const char* begin = tag.c_str() + at + name.size() + 3;
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  return end == begin ? fallback : v;
}

/// Every element `<name ...>` (the opening tag, up to '>'), with the text
/// up to the next '<' when `with_content`.
inline std::vector<std::pair<std::string, std::string>> elements(const std::string& svg, const std::string& name,
                                                                 bool with_content) {
  std::vector<std::pair<std::string, std::string>> found;
  for (size_t at = svg.find("<" + name + " "); at != std::string::npos; at = svg.find("<" + name + " ", at + 1)) {
    const size_t close = svg.find('>', at);
    if (close == std::string::npos) break;
    std::string content;
    if (with_content) content = svg.substr(close + 1, svg.find('<', close) - close - 1);
    found.emplace_back(svg.substr(at, close - at), content);
  }
  return found;
}

// The points of a path "M x y L x y ...", each with whether it draws a line
// from the previous one.
struct PathPoint {
  double x, y;
  bool line_to;
};
inline std::vector<PathPoint> path_points(const std::string& d) {
  std::vector<PathPoint> points;
  std::istringstream in(d);
  std::string token;
  char command = 'M';
  while (in >> token) {
    if (token[0] == 'M' || token[0] == 'L') {
      command = token[0];
      token = token.substr(1);
      if (token.empty() && !(in >> token)) break;
    }
    double y = 0;
    if (!(in >> y)) break;
    points.push_back({std::strtod(token.c_str(), nullptr), y, command == 'L'});
  }
  return points;
}

/// What is wrong with the layout (empty: nothing). Character width 0.62 of
/// the font size: the writer's own estimate, generous for sans-serif.
inline std::vector<std::string> layout_problems(const std::string& svg) {
  const auto roots = elements(svg, "svg", false);
  if (roots.empty()) return {"no <svg> element"};
  const std::string& root = roots.front().first;
  const double W = attribute(root, "width", 0), H = attribute(root, "height", 0),
               base = attribute(root, "font-size", 16);
  std::vector<std::string> problems;
  for (const auto& [attrs, content] : elements(svg, "text", true)) {
    if (content == "-0") problems.push_back("a tick label reads -0");
    const double font = attribute(attrs, "font-size", base);
    size_t chars = 0;
    for (size_t i = 0; i < content.size(); ++i, ++chars) {
      if (content[i] == '&') i = content.find(';', i);  // an entity is one character
    }
    const double w = 0.62 * font * static_cast<double>(chars);
    double x = attribute(attrs, "x", 0), y = attribute(attrs, "y", 0);
    const size_t translate = attrs.find("translate(");
    const bool rotated = translate != std::string::npos && attrs.find("rotate(-90)") != std::string::npos;
    if (rotated) {
      char* comma = nullptr;
      x = std::strtod(attrs.c_str() + translate + 10, &comma);
      y = std::strtod(comma + 1, nullptr);
    }
    const bool middle = attrs.find("text-anchor=\"middle\"") != std::string::npos;
    const bool end = attrs.find("text-anchor=\"end\"") != std::string::npos;
    const double a = middle ? -w / 2 : end ? -w : 0, b = a + w;
    const Box box =
        rotated ? Box{x - font, y - b, x + 0.25 * font, y - a} : Box{x + a, y - font, x + b, y + 0.25 * font};
    if (box.x0 < -0.5 || box.y0 < -0.5 || box.x1 > W + 0.5 || box.y1 > H + 0.5) {
      problems.push_back("text outside the canvas: '" + content + "'");
    }
  }
  std::vector<Box> legends;
  for (const auto& [attrs, unused] : elements(svg, "rect", false)) {
    if (attrs.find("class=\"legend\"") == std::string::npos) continue;
    const double x = attribute(attrs, "x", 0), y = attribute(attrs, "y", 0);
    legends.push_back({x, y, x + attribute(attrs, "width", 0), y + attribute(attrs, "height", 0)});
  }
  for (const auto& [attrs, unused] : elements(svg, "path", false)) {
    if (attrs.find("class=\"data\"") == std::string::npos) continue;
    const size_t d = attrs.find(" d=\"");
    const std::vector<PathPoint> points = path_points(attrs.substr(d + 4, attrs.find('"', d + 4) - d - 4));
    for (size_t i = 0; i < points.size(); ++i) {
      const PathPoint& p = points[i];
      for (const Box& l : legends) {
        // The point, and 16 points along the segment from the last one.
        bool hit = l.contains(p.x, p.y);
        for (int k = 1; i > 0 && p.line_to && k < 16 && !hit; ++k) {
          hit = l.contains(points[i - 1].x + (p.x - points[i - 1].x) * k / 16,
                           points[i - 1].y + (p.y - points[i - 1].y) * k / 16);
        }
        if (hit) problems.push_back("a legend box covers a data curve");
      }
    }
  }
  return problems;
}

}  // namespace flexcrank::testing
