#include "adit/core/utility.hpp"

#include "adit/core/geometry.hpp"
#include "core_test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace adit::core {
namespace {

using test::expect_invalid;

// Depth image of the plane through (0, 0, distance) with unit normal `n` (camera frame).
DepthImage plane_image(int w, int h, double f, const Vec3& n, double distance) {
  DepthImage img{w, h, {}, f, f, 0.5 * (w - 1), 0.5 * (h - 1)};
  img.depth.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vec3 ray((u - img.cx) / f, (v - img.cy) / f, 1.0);
      img.depth[static_cast<std::size_t>(v * w + u)] =
          static_cast<float>(n.z() * distance / n.dot(ray));
    }
  }
  return img;
}

// Exact mean |cos| between `n` and each pixel's ray.
double analytic_mean_cosine(const DepthImage& img, const Vec3& n) {
  double sum = 0.0;
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      const Vec3 ray((u - img.cx) / img.fx, (v - img.cy) / img.fy, 1.0);
      sum += std::abs(n.dot(ray)) / ray.norm();
    }
  }
  return sum / (img.width * img.height);
}

Vec3 tilted_normal(double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {std::sin(a), 0.0, -std::cos(a)};  // plane turned about the camera's vertical axis
}

TEST(ViewpointUtility, PlaneHeadOnAndTiltedGivesTheAnalyticMeanCosine) {
  for (const double deg : {0.0, 30.0, 60.0}) {
    SCOPED_TRACE(deg);
    const Vec3 n = tilted_normal(deg);
    // An 80 x 50 depth camera 40 deg wide (at 60 deg tilt a wider one sees past the plane).
    const double f = 40.0 / std::tan(20.0 * std::numbers::pi / 180.0);
    const DepthImage img = plane_image(80, 50, f, n, 3.0);
    const ViewpointUtility got = viewpoint_utility(img, 20.0);
    EXPECT_EQ(got.valid_pixels, 80u * 50u);
    EXPECT_NEAR(got.utility, analytic_mean_cosine(img, n), 0.01);
    // A narrow camera sees nearly one incidence angle: the mean cosine is cos(tilt).
    const DepthImage narrow = plane_image(64, 48, 2000.0, n, 3.0);
    EXPECT_NEAR(viewpoint_utility(narrow, 20.0).utility, std::cos(deg * std::numbers::pi / 180.0),
                0.01);
  }
}

TEST(ViewpointUtility, IgnoresZeroNanAndOutOfRangePixels) {
  const DepthImage base = plane_image(40, 30, 30.0, tilted_normal(30.0), 3.0);
  DepthImage img = base;
  img.depth[0] = 0.0f;
  img.depth[5] = std::numeric_limits<float>::quiet_NaN();
  img.depth[100] = 50.0f;  // beyond range
  img.depth[200] = std::numeric_limits<float>::infinity();
  const ViewpointUtility got = viewpoint_utility(img, 10.0);
  EXPECT_EQ(got.valid_pixels, 40u * 30u - 4u);
  EXPECT_NEAR(got.utility, viewpoint_utility(base, 10.0).utility, 1e-3);
  // Everything beyond range: no valid pixel, utility NaN.
  const ViewpointUtility none = viewpoint_utility(base, 1.0);
  EXPECT_EQ(none.valid_pixels, 0u);
  EXPECT_TRUE(std::isnan(none.utility));
  // An isolated valid pixel has no neighbour to take a gradient from.
  DepthImage lonely{3, 3, std::vector<float>(9, 0.0f), 10, 10, 1, 1};
  lonely.depth[4] = 2.0f;
  EXPECT_EQ(viewpoint_utility(lonely, 10.0).valid_pixels, 0u);
}

TEST(ViewpointUtility, RejectsInvalidImagesNamingTheField) {
  expect_invalid([] { (void)viewpoint_utility(DepthImage{0, 2, {}, 1, 1, 0, 0}, 5.0); }, "width");
  expect_invalid(
      [] {
        (void)viewpoint_utility(DepthImage{2, 2, {1, 1, 1}, 1, 1, 0, 0}, 5.0);
      },
      "width * height");
  expect_invalid([] { (void)viewpoint_utility(DepthImage{1, 1, {1}, 0, 1, 0, 0}, 5.0); }, "fx");
  expect_invalid([] { (void)viewpoint_utility(DepthImage{1, 1, {1}, 1, 1, NAN, 0}, 5.0); }, "cx");
  expect_invalid(
      [] {
        (void)viewpoint_utility(DepthImage{1, 1, {1}, 1, 1, 0, 0}, 0.0);
      },
      "max_range");
}

}  // namespace
}  // namespace adit::core
