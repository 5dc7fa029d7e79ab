// Interpolation, slices, contours and pictures against functions they must reproduce exactly.
#include <cairo.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hjzones/chart.hpp"
#include "hjzones/contour.hpp"
#include "hjzones/grid_interpolator.hpp"
#include "hjzones/interpolate.hpp"
#include "hjzones/plot.hpp"

namespace hjzones {
namespace {

std::vector<float> sample(const std::vector<Axis>& axes, double (*f)(const double*)) {
  std::vector<float> v(point_count(axes));
  std::vector<int> idx(axes.size(), 0);
  std::vector<double> x(axes.size());
  for (std::size_t flat = 0; flat < v.size(); ++flat) {
    std::size_t rest = flat;
    for (int k = int(axes.size()) - 1; k >= 0; --k) {
      idx[k] = int(rest % axes[k].points);
      rest /= axes[k].points;
      x[k] = axes[k].coordinate(idx[k]);
    }
    v[flat] = float(f(x.data()));
  }
  return v;
}

double multilinear(const double* x) {
  return 1 + 2 * x[0] - 3 * x[1] + 0.5 * x[0] * x[1] * x[2];
}

// A PNG read back with Cairo: size and premultiplied ARGB32 pixels.
class PngImage {
 public:
  explicit PngImage(const std::string& path)
      : img_(cairo_image_surface_create_from_png(path.c_str())) {}
  ~PngImage() { cairo_surface_destroy(img_); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
  cairo_status_t status() const { return cairo_surface_status(img_); }
  int width() const { return cairo_image_surface_get_width(img_); }
  int height() const { return cairo_image_surface_get_height(img_); }
  std::uint32_t pixel(int x, int y) const {
    const unsigned char* d = cairo_image_surface_get_data(img_);
    return *reinterpret_cast<const std::uint32_t*>(d + y * cairo_image_surface_get_stride(img_) +
                                                   4 * x);
  }

 private:
  cairo_surface_t* img_;
};

TEST(Interpolate, ReproducesMultilinearFunctionsExactly) {
  const std::vector<Axis> axes = {
      {"a", "", -1, 1, 5, false}, {"b", "", 0, 2, 4, false}, {"c", "", -2, 2, 6, false}};
  const auto v = sample(axes, multilinear);
  for (const auto& x : std::vector<std::array<double, 3>>{
           {0.13, 1.7, -0.4}, {-1, 0, -2}, {1, 2, 2}, {0.999, 0.001, 1.23}})
    EXPECT_NEAR(interpolate(axes, v, x), multilinear(x.data()), 1e-5);
}

TEST(Interpolate, PeriodicAxisWrapsAndBoundsAreChecked) {
  const std::vector<Axis> axes = {{"psi", "rad", 0, 4, 4, true}};  // nodes 0, 1, 2, 3
  const std::vector<float> v = {10, 20, 30, 40};
  EXPECT_NEAR(interpolate(axes, v, std::array{3.5}), 25.0, 1e-6);  // between node 3 and node 0
  EXPECT_NEAR(interpolate(axes, v, std::array{4.5}), 15.0, 1e-6);  // one period later
  EXPECT_NEAR(interpolate(axes, v, std::array{-0.5}), 25.0, 1e-6);
  const std::vector<Axis> open = {{"v_E", "m/s", 0, 3, 4, false}};
  try {
    interpolate(open, v, std::array{3.2});
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("v_E"), std::string::npos);
  }
}

// The fast interpolator's slice against the reference at each node, a periodic axis fixed.
TEST(GridInterpolator, SliceMatchesTheReferenceAtEachNode) {
  const std::vector<Axis> axes = {
      {"a", "", -1, 1, 5, false}, {"b", "", 0, 2, 4, true}, {"c", "", -2, 2, 6, false}};
  const auto v = sample(axes, multilinear);
  const GridInterpolator grid(axes);
  const Slice2D s = grid.slice(v, 2, 0, {0, 0.7, 0});  // x = c, y = a, b = 0.7
  ASSERT_EQ(s.nx, 6);
  ASSERT_EQ(s.ny, 5);
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      const std::array<double, 3> x{axes[0].coordinate(j), 0.7, axes[2].coordinate(i)};
      EXPECT_NEAR(s.values[j * s.nx + i], interpolate(axes, v, x), 1e-6);
    }
  EXPECT_THROW(grid.slice(v, 2, 1, {3, 0, 0}), std::out_of_range);  // a = 3 is off [-1, 1]
  EXPECT_THROW(grid.slice(v, 2, 2, {0, 0, 0}), std::invalid_argument);
}

TEST(Contour, CircleSegmentsLieOnTheCircle) {
  Slice2D s{{"x", "m", -2, 2, 81, false}, {"y", "m", -2, 2, 81, false}, 81, 81, {}};
  for (int j = 0; j < 81; ++j)
    for (int i = 0; i < 81; ++i)
      s.values.push_back(std::hypot(s.axis_x.coordinate(i), s.axis_y.coordinate(j)) - 1);
  const auto segs = contour(s);
  double length = 0;
  for (const Segment& g : segs) {
    EXPECT_NEAR(std::hypot(g.x0, g.y0), 1.0, 2e-3);  // linear interpolation: O(h^2 / r)
    EXPECT_NEAR(std::hypot(g.x1, g.y1), 1.0, 2e-3);
    length += std::hypot(g.x1 - g.x0, g.y1 - g.y0);
  }
  EXPECT_NEAR(length, 2 * std::numbers::pi, 0.01);
}

TEST(Plot, PngFillsTheZoneAndNothingElse) {
  Slice2D s{{"x_R", "m", -10, 10, 21, false}, {"y_R", "m", -5, 5, 11, false}, 21, 11, {}};
  for (int j = 0; j < 11; ++j)
    for (int i = 0; i < 21; ++i) s.values.push_back(s.axis_x.coordinate(i));  // zone: x <= 0
  SlicePlot p;
  p.title = "test";
  p.zone = s;
  p.baseline = s;
  const auto dir = std::filesystem::temp_directory_path() / "hjzones_plot_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "slice.png").string();
  write_slice_plot(png, p);
  EXPECT_FALSE(std::filesystem::exists(png + ".tmp"));
  const PngImage img(png);
  ASSERT_EQ(img.status(), CAIRO_STATUS_SUCCESS);
  ASSERT_EQ(img.width(), p.width);
  // Plot area [80, 780] x [40, 580]: x = -10 at 80, x = 10 at 780; x = -5 at 255, x = +5 at 605.
  const std::uint32_t left = img.pixel(255, 400), right = img.pixel(605, 400);
  EXPECT_EQ(right & 0xFFFFFFu, 0xFFFFFFu);  // white outside the zone
  EXPECT_LT((left >> 16) & 0xFF, 0xC0u);    // blue inside: little red ...
  EXPECT_GT(left & 0xFF, 0xC0u);            // ... much blue

  const std::string svg = (dir / "slice.svg").string();
  write_slice_plot(svg, p);
  EXPECT_GT(std::filesystem::file_size(svg), 1000u);
  EXPECT_THROW(write_slice_plot((dir / "slice.jpg").string(), p), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

// A straight line on log-log axes: y = x / 100 from (1e3, 10) to (1e5, 1000) passes through
// the middle of the plot area, where the pixel must have the series' colour.
TEST(Chart, LogLogLineGoesThroughTheMiddleAndBadInputIsRejected) {
  LineChart c;
  c.title = "test";
  c.series.push_back({"a", {1e3, 1e5}, {10, 1000}});
  const auto dir = std::filesystem::temp_directory_path() / "hjzones_chart_test";
  std::filesystem::create_directories(dir);
  const std::string png = (dir / "chart.png").string();
  write_line_chart(png, c);
  EXPECT_FALSE(std::filesystem::exists(png + ".tmp"));
  const PngImage img(png);
  ASSERT_EQ(img.status(), CAIRO_STATUS_SUCCESS);
  ASSERT_EQ(img.height(), c.height);
  // Plot area [90, 780] x [40, 500], each axis padded by 5 % of its span: x = 1e4 at 435,
  // y = 100 at 270.
  const std::uint32_t on = img.pixel(435, 270), off = img.pixel(300, 300);
  EXPECT_GT(on & 0xFF, ((on >> 16) & 0xFF) + 0x60);  // the first series is blue
  EXPECT_EQ(off & 0xFFFFFFu, 0xFFFFFFu);

  LineChart bad = c;
  bad.series[0].y = {1};
  EXPECT_THROW(write_line_chart(png, bad), std::invalid_argument);
  bad = c;
  bad.series[0].x[0] = 0;  // not on a logarithmic axis
  EXPECT_THROW(write_line_chart(png, bad), std::invalid_argument);
  bad.series.clear();
  EXPECT_THROW(write_line_chart(png, bad), std::invalid_argument);
  EXPECT_THROW(write_line_chart((dir / "chart.jpg").string(), c), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hjzones
