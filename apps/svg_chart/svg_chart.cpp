#include "svg_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace flexcrank::chart {
namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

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

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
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
    for (double v = std::ceil(a.lo / step) * step; v <= a.hi + 1e-12 * span; v += step) t.push_back(v);
  }
  return t;
}

// A page of panels on a grid: its size, each panel's frame, and the SVG
// opening (background, title) and closing (footnote) shared by both charts.
struct Page {
  static constexpr int pw = 420, ml = 70, mr = 15, mt = 30, mb = 45;
  int ph, cols, W, H;
  Page(size_t panels, int columns, int panel_height) : ph(panel_height) {
    cols = std::max(1, std::min(columns, static_cast<int>(panels)));
    const int rows = (static_cast<int>(panels) + cols - 1) / cols;
    W = cols * pw;
    H = rows * ph + 60;
  }
  struct Frame {
    int ox, oy;
    double x0, x1, y0, y1;  // plot area: x0 < x1, y1 (top) < y0 (bottom)
  };
  Frame frame(size_t p) const {
    const int ox = static_cast<int>(p % static_cast<size_t>(cols)) * pw;
    const int oy = 30 + static_cast<int>(p / static_cast<size_t>(cols)) * ph;
    return {ox, oy, double(ox + ml), double(ox + pw - mr), double(oy + ph - mb), double(oy + mt)};
  }
  void open(std::ostringstream& s, const std::string& title) const {
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << W / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"15\">" << esc(title) << "</text>\n";
  }
  void close(std::ostringstream& s, const std::string& footnote) const {
    s << "<text x=\"10\" y=\"" << H - 10 << "\" font-size=\"10\">" << esc(footnote) << "</text>\n</svg>\n";
  }
};

}  // namespace

std::string svg_chart(const std::string& title, const std::vector<Panel>& panels, int columns,
                      const std::string& footnote) {
  const Page page(panels.size(), columns, 300);
  std::ostringstream s;
  page.open(s, title);
  for (size_t p = 0; p < panels.size(); ++p) {
    const Panel& P = panels[p];
    const auto [ox, oy, x0, x1, y0, y1] = page.frame(p);
    (void)oy;
    std::vector<double> xs, ys;
    for (const Series& se : P.series) {
      xs.insert(xs.end(), se.x.begin(), se.x.end());
      ys.insert(ys.end(), se.y.begin(), se.y.end());
    }
    const Axis ax = make_axis(P.logx, xs), ay = make_axis(P.logy, ys);
    // Shaded ranges first (behind the curves).
    for (const auto& r : P.shaded) {
      if (!ax.valid(r.first) || !ax.valid(r.second)) continue;
      const double a = std::clamp(ax.map(r.first, x0, x1), x0, x1);
      const double b = std::clamp(ax.map(r.second, x0, x1), x0, x1);
      s << "<rect x=\"" << std::min(a, b) << "\" y=\"" << y1 << "\" width=\"" << std::max(1.0, std::abs(b - a))
        << "\" height=\"" << y0 - y1 << "\" fill=\"#bbbbbb\" fill-opacity=\"0.5\"/>\n";
    }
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
    s << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << y1 - 8 << "\" text-anchor=\"middle\" font-size=\"13\">"
      << esc(P.title) << "</text>\n"
      << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << y0 + 32 << "\" text-anchor=\"middle\">" << esc(P.xlabel)
      << "</text>\n"
      << "<text transform=\"translate(" << ox + 14 << "," << (y0 + y1) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << esc(P.ylabel) << "</text>\n";
    for (size_t k = 0; k < P.series.size(); ++k) {
      const Series& se = P.series[k];
      const char* color = kColors[k % 6];
      std::string path;
      bool pen = false;
      for (size_t i = 0; i < se.x.size() && i < se.y.size(); ++i) {
        if (!ax.valid(se.x[i]) || !ay.valid(se.y[i])) {
          pen = false;
          continue;
        }
        path += (pen ? " L" : " M") + num(ax.map(se.x[i], x0, x1)) + " " + num(ay.map(se.y[i], y0, y1));
        pen = true;
      }
      s << "<path d=\"" << path << "\" fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.5\"/>\n";
      const double ly = y1 + 14 + 14 * static_cast<double>(k);
      s << "<line x1=\"" << x1 - 110 << "\" y1=\"" << ly - 4 << "\" x2=\"" << x1 - 90 << "\" y2=\"" << ly - 4
        << "\" stroke=\"" << color << "\" stroke-width=\"2\"/><text x=\"" << x1 - 86 << "\" y=\"" << ly << "\">"
        << esc(se.label) << "</text>\n";
    }
    if (!P.shaded.empty()) {
      const double ly = y1 + 14 + 14 * static_cast<double>(P.series.size());
      s << "<rect x=\"" << x1 - 110 << "\" y=\"" << ly - 9 << "\" width=\"20\" height=\"8\" fill=\"#bbbbbb\"/>"
        << "<text x=\"" << x1 - 86 << "\" y=\"" << ly << "\">" << esc(P.shaded_label) << "</text>\n";
    }
  }
  page.close(s, footnote);
  return s.str();
}

std::string svg_map(const std::string& title, const std::vector<MapPanel>& panels, int columns,
                    const std::string& footnote) {
  const Page page(panels.size(), columns, 200);
  std::ostringstream s;
  page.open(s, title);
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
  page.close(s, footnote);
  return s.str();
}

std::string svg_mechanism_animation(const std::string& title, const std::vector<MechanismFrame>& frames, double seconds,
                                    const std::string& footnote, bool slider) {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (const MechanismFrame& f : frames) {
    auto grow = [&](double x, double y) {
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    };
    grow(f.Ax, f.Ay);
    for (const auto& [x, y] : f.nodes) grow(x, y);
  }
  const double span = std::max(x1 - x0, y1 - y0), pad = 0.08 * span;
  x0 -= pad;
  x1 += pad;
  y0 -= pad;
  y1 += pad;
  const double W = 900, scale = W / (x1 - x0), H = (y1 - y0) * scale + 70;
  auto px = [&](double x) { return (x - x0) * scale; };
  auto py = [&](double y) { return 40 + (y1 - y) * scale; };  // y up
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
    << " " << H << "\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"10\" y=\"22\" font-size=\"15\">" << title << "</text>\n"
    << "<line x1=\"0\" x2=\"" << W << "\" y1=\"" << py(0) << "\" y2=\"" << py(0)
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
  o << "<text x=\"10\" y=\"" << H - 10 << "\" font-size=\"12\" fill=\"#555\">" << footnote << "</text>\n</svg>\n";
  return o.str();
}

}  // namespace flexcrank::chart
