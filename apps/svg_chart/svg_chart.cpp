#include "svg_chart.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace flexcrank::chart {
namespace {

// Sixteen colours (Tableau 10, then six darker ones) and five markers:
// series k gets colour k % 16 and marker (k + k / 16) % 5, so that the first
// 16 series of a panel differ in colour and the first 80 in colour or marker.
const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f",
                         "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#000000"};
constexpr int kColorCount = 16, kMarkerCount = 5;
const char* color_of(size_t k) {
  return kColors[k % kColorCount];
}
int marker_of(size_t k) {
  return static_cast<int>((k + k / kColorCount) % kMarkerCount);
}

// Average advance of a sans-serif character, as a fraction of the font size
// (generous: digits and capitals are wider than the lower-case average).
constexpr double kCharWidth = 0.62;

// A marker centred at (x, y): circle, square, triangle, diamond, cross.
std::string marker(int kind, double x, double y, const char* color) {
  std::ostringstream m;
  m.precision(6);
  const double r = 3;
  switch (kind) {
    case 0:
      m << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"" << r << "\" fill=\"" << color << "\"/>";
      break;
    case 1:
      m << "<rect x=\"" << x - r << "\" y=\"" << y - r << "\" width=\"" << 2 * r << "\" height=\"" << 2 * r
        << "\" fill=\"" << color << "\"/>";
      break;
    case 2:
      m << "<path d=\"M" << x << " " << y - r - 0.5 << " L" << x + r << " " << y + r << " L" << x - r << " " << y + r
        << " Z\" fill=\"" << color << "\"/>";
      break;
    case 3:
      m << "<path d=\"M" << x << " " << y - r - 1 << " L" << x + r + 1 << " " << y << " L" << x << " " << y + r + 1
        << " L" << x - r - 1 << " " << y << " Z\" fill=\"" << color << "\"/>";
      break;
    default:
      m << "<path d=\"M" << x - r << " " << y - r << " L" << x + r << " " << y + r << " M" << x - r << " " << y + r
        << " L" << x + r << " " << y - r << "\" stroke=\"" << color << "\" stroke-width=\"1.5\"/>";
  }
  return m.str();
}

// Splits text into lines of at most `width` pixels at font size `font`,
// at spaces.
std::vector<std::string> wrap(const std::string& text, double width, double font) {
  const size_t per_line = std::max<size_t>(10, static_cast<size_t>(width / (kCharWidth * font)));
  std::vector<std::string> lines;
  std::string line, word;
  std::istringstream in(text);
  while (in >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > per_line) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

// Appends v as printf's "%.4g" would (std::to_chars with a precision is
// specified so), several times faster: a chart of 10,000 points spent more
// time in snprintf than a harmonic-balance point takes.
void append_num(std::string& out, double v) {
  char b[32];
  const std::to_chars_result r = std::to_chars(b, b + sizeof b, v, std::chars_format::general, 4);
  out.append(b, r.ptr);
}

std::string num(double v) {
  std::string out;
  append_num(out, v);
  return out;
}

struct Axis {
  bool log;
  double lo, hi;  // in data units (log10 applied when log)
  double map(double v, double a, double b) const {
    const double t = ((log ? std::log10(v) : v) - lo) / (hi - lo);
    return a + t * (b - a);
  }
  bool valid(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

Axis make_axis(bool log, std::vector<double> values) {
  Axis ax{log, 0, 1};
  double lo = INFINITY, hi = -INFINITY;
  for (double v : values) {
    if (!ax.valid(v)) continue;
    const double w = log ? std::log10(v) : v;
    lo = std::min(lo, w);
    hi = std::max(hi, w);
  }
  if (!(lo <= hi)) return ax;
  if (log) {
    lo = std::floor(lo);
    hi = std::ceil(hi);
    if (hi - lo < 1) hi = lo + 1;
  } else {
    const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(1e-12, std::abs(hi) * 0.1 + 1e-12);
    lo -= pad;
    hi += pad;
  }
  ax.lo = lo;
  ax.hi = hi;
  return ax;
}

std::vector<double> ticks(const Axis& a) {
  std::vector<double> t;
  if (a.log) {
    const int step = std::max(1, static_cast<int>(std::ceil((a.hi - a.lo) / 8)));
    for (int e = static_cast<int>(a.lo); e <= static_cast<int>(a.hi); e += step) t.push_back(std::pow(10.0, e));
  } else {
    const double span = a.hi - a.lo, raw = span / 5;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
    for (double v = std::ceil(a.lo / step) * step; v <= a.hi + 1e-12 * span; v += step) {
      t.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);  // no "-0" or 1e-17 from the accumulated steps
    }
  }
  return t;
}

// A page of panels on a grid: its size, each panel's frame (and legend
// column beside it), and the SVG opening (background, title) and closing
// (footnote) shared by both charts. Title and footnote wrap to the width.
struct Page {
  static constexpr int plot_w = 420, ml = 70, mr = 25, mt = 30, mb = 45;
  static constexpr double title_font = 15, foot_font = 10, line = 1.35;
  int ph, lw, pw, cols, rows, W, H, top;
  std::vector<std::string> title_lines, foot_lines;
  Page(size_t panels, int columns, int panel_height, int legend_width, const std::string& title,
       const std::string& footnote)
      : ph(panel_height), lw(legend_width), pw(plot_w + legend_width) {
    cols = std::max(1, std::min(columns, static_cast<int>(panels)));
    rows = (static_cast<int>(panels) + cols - 1) / cols;
    W = cols * pw;
    title_lines = wrap(title, W - 20, title_font);
    foot_lines = wrap(footnote, W - 20, foot_font);
    top = static_cast<int>(10 + title_lines.size() * title_font * line);
    H = static_cast<int>(top + rows * ph + 10 + foot_lines.size() * foot_font * line + 6);
  }
  struct Frame {
    int ox, oy;
    double x0, x1, y0, y1;  // plot area: x0 < x1, y1 (top) < y0 (bottom)
  };
  Frame frame(size_t p) const {
    const int ox = static_cast<int>(p % static_cast<size_t>(cols)) * pw;
    const int oy = top + static_cast<int>(p / static_cast<size_t>(cols)) * ph;
    return {ox, oy, double(ox + ml), double(ox + plot_w - mr), double(oy + ph - mb), double(oy + mt)};
  }
  void open(std::ostringstream& s) const {
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
      << " " << H << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    for (size_t i = 0; i < title_lines.size(); ++i) {
      s << "<text x=\"" << W / 2 << "\" y=\"" << 6 + (i + 1) * title_font * line - 4
        << "\" text-anchor=\"middle\" font-size=\"" << title_font << "\">" << esc(title_lines[i]) << "</text>\n";
    }
  }
  void close(std::ostringstream& s) const {
    const double y = top + rows * ph + 10;
    for (size_t i = 0; i < foot_lines.size(); ++i) {
      s << "<text x=\"10\" y=\"" << y + (i + 1) * foot_font * line << "\" font-size=\"" << foot_font << "\">"
        << esc(foot_lines[i]) << "</text>\n";
    }
    s << "</svg>\n";
  }
};

// Width of the legend column beside every panel: the longest label (0: no
// labels, no column).
int legend_width(const std::vector<Panel>& panels) {
  size_t longest = 0;
  for (const Panel& p : panels) {
    for (const Series& se : p.series) longest = std::max(longest, se.label.size());
    if (!p.shaded.empty()) longest = std::max(longest, p.shaded_label.size());
  }
  return longest == 0 ? 0 : static_cast<int>(std::ceil(longest * kCharWidth * 11 + 42));
}

// Axes, grid, tick labels and the three panel texts.
void draw_axes(std::ostringstream& s, const Panel& P, const Page::Frame& f, const Axis& ax, const Axis& ay) {
  const auto [ox, oy, x0, x1, y0, y1] = f;
  (void)oy;
  s << "<rect x=\"" << x0 << "\" y=\"" << y1 << "\" width=\"" << x1 - x0 << "\" height=\"" << y0 - y1
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double t : ticks(ax)) {
    const double X = ax.map(t, x0, x1);
    s << "<line x1=\"" << X << "\" y1=\"" << y0 << "\" x2=\"" << X << "\" y2=\"" << y1
      << "\" stroke=\"#e0e0e0\"/><text x=\"" << X << "\" y=\"" << y0 + 14 << "\" text-anchor=\"middle\">" << num(t)
      << "</text>\n";
  }
  for (double t : ticks(ay)) {
    const double Y = ay.map(t, y0, y1);
    s << "<line x1=\"" << x0 << "\" y1=\"" << Y << "\" x2=\"" << x1 << "\" y2=\"" << Y
      << "\" stroke=\"#e0e0e0\"/><text x=\"" << x0 - 4 << "\" y=\"" << Y + 4 << "\" text-anchor=\"end\">" << num(t)
      << "</text>\n";
  }
  // The panel title on one line over the plot: smaller when it would be
  // wider than the plot and its margins.
  const double title_font = std::min(13.0, (x1 - x0 + 60) / (kCharWidth * std::max<size_t>(1, P.title.size())));
  s << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << y1 - 8 << "\" text-anchor=\"middle\" font-size=\"" << title_font
    << "\">" << esc(P.title) << "</text>\n"
    << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << y0 + 32 << "\" text-anchor=\"middle\">" << esc(P.xlabel)
    << "</text>\n"
    << "<text transform=\"translate(" << ox + 14 << "," << (y0 + y1) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << esc(P.ylabel) << "</text>\n";
}

// A series as a polyline (gaps where a value is invalid) with its markers
// (at most ~40 of them, evenly spread over the points).
void draw_series(std::ostringstream& s, const Series& se, size_t place, const Page::Frame& f, const Axis& ax,
                 const Axis& ay) {
  const size_t k = se.style >= 0 ? static_cast<size_t>(se.style) : place;
  const char* color = color_of(k);
  std::string path, marks;
  bool pen = false;
  const size_t n = std::min(se.x.size(), se.y.size()), every = std::max<size_t>(1, n / 40);
  for (size_t i = 0; i < n; ++i) {
    if (!ax.valid(se.x[i]) || !ay.valid(se.y[i])) {
      pen = false;
      continue;
    }
    const double X = ax.map(se.x[i], f.x0, f.x1), Y = ay.map(se.y[i], f.y0, f.y1);
    path += pen ? " L" : " M";
    append_num(path, X);
    path += ' ';
    append_num(path, Y);
    if (i % every == 0) marks += marker(marker_of(k), X, Y, color);
    pen = true;
  }
  s << "<path class=\"data\" d=\"" << path << "\" fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.5\"/>\n"
    << marks << "\n";
}

// The legend in the column beside the plot: it never covers data.
void draw_legend(std::ostringstream& s, const Panel& P, const Page::Frame& f, int width) {
  const size_t entries = P.series.size() + (P.shaded.empty() ? 0 : 1);
  if (width == 0 || entries == 0) return;
  const double lx = f.x1 + 10, ly = f.y1, h = 14.0 * entries + 8;
  s << "<rect class=\"legend\" x=\"" << lx << "\" y=\"" << ly << "\" width=\"" << width - 20 << "\" height=\"" << h
    << "\" fill=\"white\" stroke=\"#999\"/>\n";
  for (size_t place = 0; place < P.series.size(); ++place) {
    const double y = ly + 15 + 14.0 * place;
    const size_t k = P.series[place].style >= 0 ? static_cast<size_t>(P.series[place].style) : place;
    s << "<line x1=\"" << lx + 6 << "\" y1=\"" << y - 4 << "\" x2=\"" << lx + 26 << "\" y2=\"" << y - 4
      << "\" stroke=\"" << color_of(k) << "\" stroke-width=\"2\"/>" << marker(marker_of(k), lx + 16, y - 4, color_of(k))
      << "<text x=\"" << lx + 30 << "\" y=\"" << y << "\">" << esc(P.series[place].label) << "</text>\n";
  }
  if (!P.shaded.empty()) {
    const double y = ly + 15 + 14.0 * P.series.size();
    s << "<rect x=\"" << lx + 6 << "\" y=\"" << y - 9 << "\" width=\"20\" height=\"8\" fill=\"#bbbbbb\"/>"
      << "<text x=\"" << lx + 30 << "\" y=\"" << y << "\">" << esc(P.shaded_label) << "</text>\n";
  }
}

}  // namespace

std::string svg_chart(const std::string& title, const std::vector<Panel>& panels, int columns,
                      const std::string& footnote) {
  const int lw = legend_width(panels);
  const Page page(panels.size(), columns, 300, lw, title, footnote);
  std::ostringstream s;
  page.open(s);
  for (size_t p = 0; p < panels.size(); ++p) {
    const Panel& P = panels[p];
    const Page::Frame f = page.frame(p);
    std::vector<double> xs, ys;
    for (const Series& se : P.series) {
      xs.insert(xs.end(), se.x.begin(), se.x.end());
      ys.insert(ys.end(), se.y.begin(), se.y.end());
    }
    const Axis ax = make_axis(P.logx, xs), ay = make_axis(P.logy, ys);
    // Shaded ranges first (behind the curves).
    for (const auto& r : P.shaded) {
      if (!ax.valid(r.first) || !ax.valid(r.second)) continue;
      const double a = std::clamp(ax.map(r.first, f.x0, f.x1), f.x0, f.x1);
      const double b = std::clamp(ax.map(r.second, f.x0, f.x1), f.x0, f.x1);
      s << "<rect x=\"" << std::min(a, b) << "\" y=\"" << f.y1 << "\" width=\"" << std::max(1.0, std::abs(b - a))
        << "\" height=\"" << f.y0 - f.y1 << "\" fill=\"#bbbbbb\" fill-opacity=\"0.5\"/>\n";
    }
    draw_axes(s, P, f, ax, ay);
    for (size_t k = 0; k < P.series.size(); ++k) draw_series(s, P.series[k], k, f, ax, ay);
    draw_legend(s, P, f, lw);
  }
  page.close(s);
  return s.str();
}

std::string svg_map(const std::string& title, const std::vector<MapPanel>& panels, int columns,
                    const std::string& footnote) {
  const Page page(panels.size(), columns, 200, 0, title, footnote);
  std::ostringstream s;
  page.open(s);
  for (size_t p = 0; p < panels.size(); ++p) {
    const MapPanel& P = panels[p];
    const auto [ox, oy, x0, x1, y0, y1] = page.frame(p);
    (void)oy;
    const Axis ax = make_axis(true, P.x);
    const size_t nr = std::max<size_t>(1, P.rows.size());
    const double rh = (y0 - y1) / static_cast<double>(nr);
    for (size_t r = 0; r < P.rows.size(); ++r) {
      const double top = y0 - (static_cast<double>(r) + 1) * rh;
      for (size_t i = 0; i < P.x.size(); ++i) {
        // Cell edges at the geometric midpoints between neighbours.
        const double lo = i == 0 ? P.x[0] * P.x[0] / P.x[std::min<size_t>(1, P.x.size() - 1)] : P.x[i - 1];
        const double hi = i + 1 < P.x.size() ? P.x[i + 1] : P.x[i] * P.x[i] / lo;
        const double a = ax.map(std::sqrt(lo * P.x[i]), x0, x1), b = ax.map(std::sqrt(P.x[i] * hi), x0, x1);
        const bool bad = r < P.unstable.size() && i < P.unstable[r].size() && P.unstable[r][i];
        s << "<rect x=\"" << std::clamp(a, x0, x1) << "\" y=\"" << top << "\" width=\""
          << std::max(0.5, std::clamp(b, x0, x1) - std::clamp(a, x0, x1)) << "\" height=\"" << rh << "\" fill=\""
          << (bad ? "#d62728" : "#e8f4e8") << "\"/>\n";
      }
      s << "<text x=\"" << x0 - 4 << "\" y=\"" << top + rh / 2 + 4 << "\" text-anchor=\"end\">" << esc(P.rows[r])
        << "</text>\n";
    }
    s << "<rect x=\"" << x0 << "\" y=\"" << y1 << "\" width=\"" << x1 - x0 << "\" height=\"" << y0 - y1
      << "\" fill=\"none\" stroke=\"black\"/>\n";
    for (double t : ticks(ax)) {
      const double X = ax.map(t, x0, x1);
      s << "<text x=\"" << X << "\" y=\"" << y0 + 14 << "\" text-anchor=\"middle\">" << num(t) << "</text>\n";
    }
    s << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << y1 - 8 << "\" text-anchor=\"middle\" font-size=\"13\">"
      << esc(P.title) << "</text>\n<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << y0 + 32 << "\" text-anchor=\"middle\">"
      << esc(P.xlabel) << "</text>\n<text transform=\"translate(" << ox + 14 << "," << (y0 + y1) / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << esc(P.ylabel) << "</text>\n";
  }
  page.close(s);
  return s.str();
}

namespace {
// The extent of every frame (the pivot O included), padded by 8%.
std::array<double, 4> scene_bounds(const std::vector<MechanismFrame>& frames) {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  for (const MechanismFrame& f : frames) {
    grow(f.Ax, f.Ay);
    for (const auto& [x, y] : f.nodes) grow(x, y);
  }
  const double pad = 0.08 * std::max(x1 - x0, y1 - y0);
  return {x0 - pad, x1 + pad, y0 - pad, y1 + pad};
}
}  // namespace

std::string svg_mechanism_animation(const std::string& title, const std::vector<MechanismFrame>& frames, double seconds,
                                    const std::string& footnote, bool slider) {
  const std::array<double, 4> bounds = scene_bounds(frames);
  const double x0 = bounds[0], x1 = bounds[1], y0 = bounds[2], y1 = bounds[3];
  const double W = 900, scale = W / (x1 - x0);
  const std::vector<std::string> title_lines = wrap(title, W - 20, 15), foot_lines = wrap(footnote, W - 20, 12);
  const double top = 12 + 20.0 * title_lines.size(), H = (y1 - y0) * scale + top + 16 + 16.0 * foot_lines.size();
  auto px = [&](double x) { return (x - x0) * scale; };
  auto py = [&](double y) { return top + (y1 - y) * scale; };  // y up
  std::ostringstream o;
  o.precision(6);
  auto values = [&](auto point) {
    std::string v;
    for (size_t k = 0; k <= frames.size(); ++k) v += (k ? ";" : "") + point(frames[k % frames.size()]);
    return v;
  };
  const std::string dur = std::to_string(seconds) + "s";
  auto anim = [&](const std::string& attr, const std::string& v) {
    return "<animate attributeName=\"" + attr + "\" dur=\"" + dur + "\" repeatCount=\"indefinite\" values=\"" + v +
           "\"/>";
  };
  auto pt = [&](double x, double y) {
    std::ostringstream p;
    p.precision(6);
    p << px(x) << "," << py(y);
    return p.str();
  };
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (size_t i = 0; i < title_lines.size(); ++i) {
    o << "<text x=\"10\" y=\"" << 22 + 20.0 * i << "\" font-size=\"15\">" << esc(title_lines[i]) << "</text>\n";
  }
  o << "<line x1=\"0\" x2=\"" << W << "\" y1=\"" << py(0) << "\" y2=\"" << py(0)
    << "\" stroke=\"#bbb\" stroke-dasharray=\"6,4\"/>\n"
    << "<circle cx=\"" << px(0) << "\" cy=\"" << py(0) << "\" r=\"5\" fill=\"black\"/>\n";
  const MechanismFrame& f0 = frames.front();
  // Static attributes are the first frame (what renderers without SMIL show).
  o << "<line stroke=\"#444\" stroke-width=\"6\" x1=\"" << px(0) << "\" y1=\"" << py(0) << "\" x2=\"" << px(f0.Ax)
    << "\" y2=\"" << py(f0.Ay) << "\">"
    << anim("x2", values([&](const MechanismFrame& f) { return std::to_string(px(f.Ax)); }))
    << anim("y2", values([&](const MechanismFrame& f) { return std::to_string(py(f.Ay)); })) << "</line>\n";
  auto polyline = [&](const MechanismFrame& f) {
    std::string p = pt(f.Ax, f.Ay);
    for (const auto& [x, y] : f.nodes) p += " " + pt(x, y);
    return p;
  };
  o << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"4\" points=\"" << polyline(f0) << "\">"
    << anim("points", values(polyline)) << "</polyline>\n";
  const double bw = 0.05 * (x1 - x0) * scale, bh = 0.6 * bw;
  if (slider) {
    o << "<rect fill=\"#d62728\" fill-opacity=\"0.6\" width=\"" << bw << "\" height=\"" << bh << "\" y=\""
      << py(0) - bh / 2 << "\" x=\"" << px(f0.nodes.back().first) - bw / 2 << "\">"
      << anim("x", values([&](const MechanismFrame& f) { return std::to_string(px(f.nodes.back().first) - bw / 2); }))
      << "</rect>\n";
  } else {
    o << "<circle fill=\"#d62728\" fill-opacity=\"0.6\" r=\"" << bh << "\" cx=\"" << px(f0.nodes.back().first)
      << "\" cy=\"" << py(f0.nodes.back().second) << "\">"
      << anim("cx", values([&](const MechanismFrame& f) { return std::to_string(px(f.nodes.back().first)); }))
      << anim("cy", values([&](const MechanismFrame& f) { return std::to_string(py(f.nodes.back().second)); }))
      << "</circle>\n";
  }
  for (size_t i = 0; i < f0.nodes.size(); ++i) {
    o << "<circle r=\"3.5\" fill=\"#1f77b4\" cx=\"" << px(f0.nodes[i].first) << "\" cy=\"" << py(f0.nodes[i].second)
      << "\">" << anim("cx", values([&](const MechanismFrame& f) { return std::to_string(px(f.nodes[i].first)); }))
      << anim("cy", values([&](const MechanismFrame& f) { return std::to_string(py(f.nodes[i].second)); }))
      << "</circle>\n";
  }
  for (size_t i = 0; i < foot_lines.size(); ++i) {
    o << "<text x=\"10\" y=\"" << H - 8 - 16.0 * (foot_lines.size() - 1 - i) << "\" font-size=\"12\" fill=\"#555\">"
      << esc(foot_lines[i]) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace flexcrank::chart
