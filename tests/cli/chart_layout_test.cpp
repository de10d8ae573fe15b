// Every chart the CLI writes, read as a person would read it
// (svg_layout.h): text inside the canvas, no "-0" tick label, no legend
// over a curve.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_support.h"
#include "svg_layout.h"

namespace flexcrank::testing {
namespace {

const std::string kModels = FLEXCRANK_MODELS_DIR;

void expect_readable(const std::string& path) {
  const std::string svg = slurp(path);
  ASSERT_FALSE(svg.empty()) << path;
  for (const std::string& p : layout_problems(svg)) ADD_FAILURE() << path << ": " << p;
}

TEST(ChartLayout, SweepCharts) {
  const std::string dir = temp_dir();
  const Outcome r = run("sweep " + kModels + "/fung_chen_1997.urdf --omega-min 50 --omega-max 5000 --points 12 " +
                        "--lambda 0.1,0.2 --bc slider,pinned --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"sweep_slider.svg", "sweep_pinned.svg", "sweep_lambda_0.1.svg", "sweep_lambda_0.2.svg"}) {
    expect_readable(dir + "/" + f);
  }
}

TEST(ChartLayout, StabilityMap) {
  const std::string dir = temp_dir();
  const Outcome r =
      run("stability " + kModels + "/fung_chen_1997.urdf --omega-min 50 --omega-max 5000 --points 4 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  expect_readable(dir + "/stability.svg");
}

TEST(ChartLayout, WorkPrecisionAndLinearization) {
  const std::string dir = temp_dir();
  Outcome r = run("workprecision " + kModels + "/fung_chen_1997.urdf --elements 2 --max-cpu 0.01 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  expect_readable(dir + "/workprecision.svg");
  r = run("linearization " + kModels + "/fung_chen_1997.urdf --points 4 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  expect_readable(dir + "/linearization.svg");
}

TEST(ChartLayout, CorotationalChartAndRodAnimation) {
  const std::string dir = temp_dir();
  Outcome r =
      run("corotational " + kModels + "/fung_chen_1997_compressor.urdf --element 2-node --chart " + dir + "/c.svg");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_readable(dir + "/c.svg");
  r = run("simulate " + kModels + "/fung_chen_1997.urdf --animate " + dir + "/a.svg");
  ASSERT_EQ(r.status, 0) << r.err;
  expect_readable(dir + "/a.svg");
}

// The checker itself finds what it is meant to find.
TEST(ChartLayout, CheckerFindsOverflowMinusZeroAndCoveredCurves) {
  const std::string svg =
      "<svg width=\"100\" height=\"50\" font-size=\"10\">"
      "<text x=\"90\" y=\"20\">a long label</text><text x=\"10\" y=\"40\">-0</text>"
      "<rect class=\"legend\" x=\"40\" y=\"0\" width=\"20\" height=\"20\"/>"
      "<path class=\"data\" d=\" M30 10 L70 10\"/></svg>";
  const std::vector<std::string> p = layout_problems(svg);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], "text outside the canvas: 'a long label'");
  EXPECT_EQ(p[1], "a tick label reads -0");
  EXPECT_EQ(p[2], "a legend box covers a data curve");
  EXPECT_TRUE(layout_problems("<svg width=\"100\" height=\"50\"><text x=\"5\" y=\"20\">ok</text></svg>").empty());
}

}  // namespace
}  // namespace flexcrank::testing
