// The plot library: ticks, labels, CSV tables, and rendered files checked pixel by pixel.
#include "plot/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "runtime/core/errors.h"

#ifdef AEROBLOCKS_HAVE_QT
#include <QtGui/QImage>
#endif

namespace fs = std::filesystem;
using namespace aeroblocks;
using namespace aeroblocks::plot;

namespace {

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("aeroblocks_plot_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Two horizontal lines on fixed [0,1] x [0,1] axes: "half" at y = 0.5 for x in [0.2, 0.8],
// "quarter" at y = 0.25 over the whole axis.
Figure two_lines_figure() {
  Figure f;
  f.title = "Two horizontal lines";
  f.width = 800;
  f.panel_height = 400;
  f.x_min = 0.0;
  f.x_max = 1.0;
  Panel p;
  p.title = "panel";
  p.y_label = "y [-]";
  p.y_min = 0.0;
  p.y_max = 1.0;
  p.series.push_back({"half", {0.2, 0.5, 0.8}, {0.5, 0.5, 0.5}, "#FF0000"});
  p.series.push_back({"quarter", {0.0, 1.0}, {0.25, 0.25}, "#0000FF"});
  f.panels.push_back(p);
  return f;
}

}  // namespace

TEST(PlotTicks, StepsAreOneTwoFiveTimesAPowerOfTen) {
  const Ticks unit = nice_ticks(0.0, 1.0, 5);  // raw step 0.2
  EXPECT_DOUBLE_EQ(unit.step, 0.2);
  ASSERT_EQ(unit.values.size(), 6u);
  EXPECT_DOUBLE_EQ(unit.values.front(), 0.0);
  EXPECT_DOUBLE_EQ(unit.values.back(), 1.0);

  const Ticks wide = nice_ticks(-3.7, 12.1, 6);  // raw 2.63 -> 2
  EXPECT_DOUBLE_EQ(wide.step, 2.0);
  EXPECT_DOUBLE_EQ(wide.values.front(), -2.0);
  EXPECT_DOUBLE_EQ(wide.values.back(), 12.0);
  EXPECT_EQ(wide.values.size(), 8u);

  const Ticks small = nice_ticks(0.0, 0.0042, 4);  // raw 1.05e-3 -> 1e-3
  EXPECT_NEAR(small.step, 1e-3, 1e-18);
  EXPECT_EQ(small.values.size(), 5u);

  const Ticks five = nice_ticks(0.0, 100.0, 4);  // raw 25 = 2.5 x 10 rounds to 2 x 10
  EXPECT_DOUBLE_EQ(five.step, 20.0);
}

TEST(PlotTicks, LimitsWidenToWholeStepsAndConstantDataGetsARange) {
  auto [lo, hi] = nice_limits(0.03, 0.97, 5);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  auto [clo, chi] = nice_limits(5.0, 5.0, 5);
  EXPECT_LT(clo, 5.0);
  EXPECT_GT(chi, 5.0);
  // Ticks at the step the limits were widened with label both ends.
  auto [tlo, thi] = nice_limits(-0.0712, 0.0748, 5);  // raw step 0.029 -> 0.02
  EXPECT_NEAR(tlo, -0.08, 1e-15);
  EXPECT_NEAR(thi, 0.08, 1e-15);
  const Ticks t = ticks_at(tlo, thi, 0.02);
  ASSERT_EQ(t.values.size(), 9u);
  EXPECT_NEAR(t.values.front(), -0.08, 1e-15);
  EXPECT_NEAR(t.values.back(), 0.08, 1e-15);
  EXPECT_EQ(t.values[4], 0.0);
  auto [zlo, zhi] = nice_limits(0.0, 0.0, 5);
  EXPECT_LT(zlo, 0.0);
  EXPECT_GT(zhi, 0.0);
}

TEST(PlotTicks, LabelsUseTheDecimalsTheStepNeeds) {
  EXPECT_EQ(format_tick(0.1 + 0.2, 0.1), "0.3");
  EXPECT_EQ(format_tick(-1e-17, 0.5), "0.0");
  EXPECT_EQ(format_tick(20.0, 5.0), "20");
  EXPECT_EQ(format_tick(0.025, 0.005), "0.025");
  EXPECT_EQ(format_tick(2e6, 1e6), "2e6");
  EXPECT_EQ(format_tick(1.5e6, 5e5), "1.5e6");
  EXPECT_EQ(format_tick(3e-5, 1e-5), "3e-5");
}

TEST(PlotCsv, ReadsTheSimulatorFormatAndNamesUnknownColumns) {
  const fs::path csv = temp_dir() / "signals.csv";
  {
    std::ofstream out(csv);
    out << "t,h,theta\n0,0,0.5\n0.5,1e-3,nan\n1,2e-3,0.25\n";
  }
  const Table table = read_csv(csv);
  ASSERT_EQ(table.columns, (std::vector<std::string>{"t", "h", "theta"}));
  EXPECT_DOUBLE_EQ(table.column("h")[2], 2e-3);
  EXPECT_TRUE(std::isnan(table.column("theta")[1]));
  try {
    table.column("thetta", csv.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(csv.string()), std::string::npos) << what;
    EXPECT_NE(what.find("'theta'"), std::string::npos) << what;
  }
  const Figure grouped = figure_from_table(table, {{"h", "theta"}, {"theta"}});
  ASSERT_EQ(grouped.panels.size(), 2u);
  EXPECT_EQ(grouped.panels[0].series.size(), 2u);
  EXPECT_EQ(grouped.panels[0].series[1].y.size(), 3u);
  EXPECT_EQ(grouped.panels[0].series[0].x, table.column("t"));

  const fs::path bad = temp_dir() / "bad.csv";
  {
    std::ofstream out(bad);
    out << "t,h\n0,0\n1\n";
  }
  EXPECT_THROW(read_csv(bad), InputError);
}

TEST(PlotRender, RefusesUnknownExtensionsAndMismatchedSeries) {
  Figure f = two_lines_figure();
  EXPECT_THROW(render(f, temp_dir() / "plot.jpg"), InputError);
  f.panels[0].series[0].y.pop_back();
  if (available()) {
    EXPECT_THROW(render(f, temp_dir() / "plot.png"), InputError);
  }
  EXPECT_THROW(render(Figure{}, temp_dir() / "empty.png"), InputError);
}

#ifndef AEROBLOCKS_HAVE_QT
TEST(PlotRender, WithoutQtSaysWhatToInstall) {
  try {
    render(two_lines_figure(), temp_dir() / "plot.png");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plotting needs Qt 6 (qt6-base-dev, qt6-svg-dev)"), std::string::npos);
  }
}
#else

namespace {

bool near_color(QRgb pixel, QRgb want, int tolerance) {
  return std::abs(qRed(pixel) - qRed(want)) <= tolerance && std::abs(qGreen(pixel) - qGreen(want)) <= tolerance &&
         std::abs(qBlue(pixel) - qBlue(want)) <= tolerance;
}

// The frame of the plot area found from the image alone: the rows and columns where a long
// run of dark grey pixels is.
struct Frame {
  int top = -1, bottom = -1, left = -1, right = -1;
};
Frame find_frame(const QImage& image) {
  const QRgb frame_color = qRgb(0x44, 0x44, 0x44);
  Frame f;
  std::vector<int> rows, cols;
  for (int y = 0; y < image.height(); ++y) {
    int count = 0;
    for (int x = 0; x < image.width(); ++x) count += near_color(image.pixel(x, y), frame_color, 12);
    if (count > image.width() / 2) rows.push_back(y);
  }
  for (int x = 0; x < image.width(); ++x) {
    int count = 0;
    for (int y = 0; y < image.height(); ++y) count += near_color(image.pixel(x, y), frame_color, 12);
    if (count > image.height() / 2) cols.push_back(x);
  }
  if (rows.size() == 2 && cols.size() == 2) f = {rows[0], rows[1], cols[0], cols[1]};
  return f;
}

}  // namespace

TEST(PlotRender, PngPixelsOfAHorizontalLineAreWhereTheAxesPutThem) {
  const fs::path png = temp_dir() / "lines.png";
  fs::remove(png);
  render(two_lines_figure(), png);
  ASSERT_TRUE(fs::exists(png));
  QImage image(QString::fromStdString(png.string()));
  ASSERT_FALSE(image.isNull());
  EXPECT_EQ(image.width(), 800);
  EXPECT_GT(image.height(), 400);
  EXPECT_LT(image.height(), 400 + 200);

  const Frame frame = find_frame(image);
  ASSERT_GE(frame.top, 0) << "the plot frame was not found";
  ASSERT_GT(frame.bottom - frame.top, 200);
  ASSERT_GT(frame.right - frame.left, 500);

  // The axis maps y = 1 to the top frame row and y = 0 to the bottom one, x likewise.
  const double row_half = frame.top + 0.5 * (frame.bottom - frame.top);
  const double row_quarter = frame.top + 0.75 * (frame.bottom - frame.top);
  const auto column = [&](double x) { return frame.left + x * (frame.right - frame.left); };
  const QRgb red = qRgb(255, 0, 0), blue = qRgb(0, 0, 255);

  auto rows_with = [&](int x, QRgb color) {
    std::vector<int> rows;
    for (int y = frame.top + 1; y < frame.bottom; ++y)
      if (near_color(image.pixel(x, y), color, 40)) rows.push_back(y);
    return rows;
  };
  for (double x : {0.3, 0.5, 0.7}) {
    const auto red_rows = rows_with(static_cast<int>(column(x)), red);
    ASSERT_FALSE(red_rows.empty()) << "no red pixel at x = " << x;
    EXPECT_LE(std::abs(red_rows.front() - row_half), 1.5);
    EXPECT_LE(std::abs(red_rows.back() - row_half), 1.5);
    const auto blue_rows = rows_with(static_cast<int>(column(x)), blue);
    ASSERT_FALSE(blue_rows.empty()) << "no blue pixel at x = " << x;
    EXPECT_LE(std::abs(blue_rows.front() - row_quarter), 1.5);
    EXPECT_LE(std::abs(blue_rows.back() - row_quarter), 1.5);
  }
  // The red line starts at x = 0.2 and ends at x = 0.8 (round caps add a pixel).
  const int y = static_cast<int>(std::lround(row_half));
  int first = -1, last = -1;
  for (int x = frame.left + 1; x < frame.right; ++x) {
    if (near_color(image.pixel(x, y), red, 60)) {
      if (first < 0) first = x;
      last = x;
    }
  }
  EXPECT_NEAR(first, column(0.2), 2.5);
  EXPECT_NEAR(last, column(0.8), 2.5);
  EXPECT_TRUE(rows_with(static_cast<int>(column(0.1)), red).empty());
}

TEST(PlotRender, SvgHoldsOnePolylinePerSeries) {
  const fs::path svg = temp_dir() / "lines.svg";
  fs::remove(svg);
  render(two_lines_figure(), svg);
  const std::string text = read_file(svg);
  ASSERT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("Two horizontal lines"), std::string::npos);

  // Each series is a polyline; read back the coordinates of the red and the blue one.
  std::map<std::string, std::vector<std::pair<double, double>>> lines;
  const std::regex polyline(R"re(<polyline[^>]*points="([^"]*)")re");
  const std::regex group_stroke(R"re(stroke="(#[0-9a-fA-F]{6})")re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), polyline); it != std::sregex_iterator(); ++it) {
    // The stroke colour is on the enclosing <g>: the last stroke= before the polyline.
    const std::string before = text.substr(0, it->position());
    std::string stroke;
    for (auto s = std::sregex_iterator(before.begin(), before.end(), group_stroke); s != std::sregex_iterator(); ++s)
      stroke = (*s)[1];
    std::vector<std::pair<double, double>> points;
    std::stringstream coords((*it)[1].str());
    std::string pair;
    while (coords >> pair) {
      const auto comma = pair.find(',');
      points.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
    }
    lines[stroke] = points;
  }
  ASSERT_TRUE(lines.count("#ff0000")) << text.substr(0, 3000);
  ASSERT_TRUE(lines.count("#0000ff"));
  const auto& red = lines["#ff0000"];
  const auto& blue = lines["#0000ff"];
  ASSERT_EQ(red.size(), 3u);
  ASSERT_EQ(blue.size(), 2u);
  for (const auto& p : red) EXPECT_DOUBLE_EQ(p.second, red[0].second);
  // x in [0.2, 0.8] against the blue line's [0, 1]: the same affine map.
  const double span = blue[1].first - blue[0].first;
  EXPECT_NEAR((red[0].first - blue[0].first) / span, 0.2, 1e-3);
  EXPECT_NEAR((red[2].first - blue[0].first) / span, 0.8, 1e-3);
  // y = 0.5 is above y = 0.25, and y = 0 maps 0.25 / 0.25 as far below again.
  EXPECT_LT(red[0].second, blue[0].second);
}

TEST(PlotRender, ManyPanelsFromACsvAndLongSeriesAreDecimated) {
  const fs::path csv = temp_dir() / "response.csv";
  {
    std::ofstream out(csv);
    out.precision(17);
    out << "t,h,theta,delta\n";
    for (int i = 0; i <= 20000; ++i) {
      const double t = i * 5e-4;
      out << t << ',' << 0.01 * std::exp(-0.3 * t) * std::sin(2 * M_PI * 2.1 * t) << ','
          << 0.035 * std::exp(-0.25 * t) * std::cos(2 * M_PI * 4.2 * t) << ','
          << std::clamp(0.4 * std::sin(2 * M_PI * 4.2 * t + 0.3), -0.2094, 0.2094) << '\n';
    }
  }
  const fs::path png = temp_dir() / "response.png";
  const fs::path svg = temp_dir() / "response.svg";
  plot_csv(csv, png, {"h", "theta+delta"}, "BACT response");
  plot_csv(csv, svg);
  EXPECT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 10000u);
  // Decimation keeps the SVG small: at most 4 points per pixel column and series.
  EXPECT_LT(fs::file_size(svg), 3u * 4u * 1200u * 30u);
  QImage image(QString::fromStdString(png.string()));
  EXPECT_EQ(image.width(), 1200);
}
#endif
