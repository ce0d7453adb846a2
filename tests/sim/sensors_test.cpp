#include "adit/sim/mesh.hpp"
#include "adit/sim/sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace adit::sim {
namespace {

const Eigen::AlignedBox3d kRoom(core::Vec3(0, 0, 0), core::Vec3(10, 6, 4));

// A large plane x = `x` facing -x, as two triangles.
TriangleMesh wall_at(double x) {
  TriangleMesh m;
  m.vertices = {{x, -50, -50}, {x, 50, -50}, {x, 50, 50}, {x, -50, 50}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};
  return m;
}

LidarConfig exact_lidar() {
  LidarConfig c;
  c.range_noise_std = 0.0;
  c.offset = core::Vec3::Zero();
  return c;
}

TEST(Lidar, ClosedRoomReturnsEveryBeamAtTheExactRange) {
  const RayCaster room(make_box(kRoom));
  const Lidar lidar(exact_lidar());
  std::mt19937_64 rng(1);
  const core::Vec3 o(3, 2, 1.5);
  const auto cloud = lidar.scan(room, o, 0.4, 2.5, 7, rng);
  EXPECT_EQ(cloud.points.size(), 32U * 512U);
  EXPECT_TRUE(cloud.no_returns.empty());
  EXPECT_EQ(cloud.max_range, exact_lidar().max_range);
  EXPECT_EQ(cloud.sequence, 7U);
  EXPECT_DOUBLE_EQ(cloud.stamp_s, 2.5);
  for (const auto& p : cloud.points) {
    // Every return lies on the room's boundary.
    const double to_boundary = std::min({p.x(), 10 - p.x(), p.y(), 6 - p.y(), p.z(), 4 - p.z()});
    EXPECT_LT(std::abs(to_boundary), 1e-3);
    // And within the beam's elevation band.
    const core::Vec3 d = (p - o).normalized();
    EXPECT_LE(std::abs(std::asin(d.z())), std::numbers::pi / 4 + 1e-4);
  }
}

TEST(Lidar, RangeLimitsDropFarAndNearReturns) {
  const RayCaster room(make_box(kRoom));
  LidarConfig config = exact_lidar();
  config.max_range = 2.5;
  const Lidar lidar(config);
  std::mt19937_64 rng(1);
  const core::Vec3 o(3, 2, 1.5);
  const auto cloud = lidar.scan(room, o, 0.0, 0.0, 1, rng);
  EXPECT_GT(cloud.points.size(), 0U);
  EXPECT_LT(cloud.points.size(), 32U * 512U);
  for (const auto& p : cloud.points) EXPECT_LE((p - o).norm(), 2.5 + 1e-4);
  // The beams beyond the range are the no-return ones (free space up to 2.5 m), unit, and
  // reach the room's boundary only beyond 2.5 m.
  EXPECT_EQ(cloud.points.size() + cloud.no_returns.size(), 32U * 512U);
  EXPECT_EQ(cloud.max_range, 2.5);
  for (const auto& d : cloud.no_returns) {
    EXPECT_NEAR(d.norm(), 1.0, 1e-6);
    EXPECT_FALSE(room.cast(o, d, 2.5)) << "a beam with a return counted as none";
  }
  config.max_range = 50.0;
  config.min_range = 1.6;  // the floor is 1.5 m below: straight-down returns vanish
  const auto near = Lidar(config).scan(room, o, 0.0, 0.0, 1, rng);
  for (const auto& p : near.points) EXPECT_GE((p - o).norm(), 1.6 - 1e-4);
}

TEST(Lidar, NoiseHasTheConfiguredSpread) {
  const RayCaster plane(wall_at(5.0));
  LidarConfig config = exact_lidar();
  config.range_noise_std = 0.05;
  const Lidar lidar(config);
  std::mt19937_64 rng(3);
  const auto cloud = lidar.scan(plane, core::Vec3::Zero(), 0.0, 0.0, 1, rng);
  ASSERT_GT(cloud.points.size(), 1000U);
  double sum = 0.0;
  double sum2 = 0.0;
  for (const auto& p : cloud.points) {
    const core::Vec3 d = p.normalized();
    const double err = p.norm() - 5.0 / d.x();
    sum += err;
    sum2 += err * err;
  }
  const double n = static_cast<double>(cloud.points.size());
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.01);
}

TEST(Lidar, NoiseFollowsTheSeedAndIsFreshEverySweep) {
  const RayCaster plane(wall_at(5.0));
  LidarConfig config = exact_lidar();
  config.range_noise_std = 0.05;
  const Lidar lidar(config);
  std::mt19937_64 a(11);
  std::mt19937_64 b(11);
  const auto first = lidar.scan(plane, core::Vec3::Zero(), 0.0, 0.0, 1, a);
  const auto again = lidar.scan(plane, core::Vec3::Zero(), 0.0, 0.0, 1, b);
  const auto second = lidar.scan(plane, core::Vec3::Zero(), 0.0, 0.1, 2, a);
  ASSERT_EQ(first.points.size(), again.points.size());
  ASSERT_EQ(first.points.size(), second.points.size());
  std::size_t same = 0;
  for (std::size_t i = 0; i < first.points.size(); ++i) {
    EXPECT_EQ(first.points[i], again.points[i]);
    if (first.points[i] == second.points[i]) ++same;
  }
  EXPECT_LT(same, first.points.size() / 100) << "consecutive sweeps repeat their noise";
}

TEST(Lidar, RejectsBadConfiguration) {
  LidarConfig c;
  c.beams = 0;
  EXPECT_THROW(Lidar{c}, std::invalid_argument);
  c = LidarConfig{};
  c.max_range = 0.1;
  EXPECT_THROW(Lidar{c}, std::invalid_argument);
  c = LidarConfig{};
  c.rate_hz = std::nan("");
  EXPECT_THROW(Lidar{c}, std::invalid_argument);
  c = LidarConfig{};
  c.beams = 100000;  // beams x columns would overflow int
  c.columns = 100000;
  EXPECT_THROW(Lidar{c}, std::invalid_argument);
  DepthCameraConfig k;
  k.width = 70000;
  EXPECT_THROW(DepthCamera{k}, std::invalid_argument);
}

DepthCameraConfig exact_camera() {
  DepthCameraConfig c;
  c.depth_noise_std = 0.0;
  return c;
}

TEST(DepthCamera, IntrinsicsSpanTheFieldOfView) {
  const auto k = exact_camera().intrinsics();
  EXPECT_EQ(k.width, 160);
  EXPECT_EQ(k.height, 100);
  // The outer pixel edges lie at +-hfov/2 and +-vfov/2.
  const auto left = k.ray(-0.5, k.cy);
  EXPECT_NEAR(std::atan2(-left.x(), left.z()), 69.5 / 2 * std::numbers::pi / 180, 1e-9);
  const auto top = k.ray(k.cx, -0.5);
  EXPECT_NEAR(std::atan2(-top.y(), top.z()), 22.5 * std::numbers::pi / 180, 1e-9);
}

TEST(DepthCamera, FrontoParallelPlaneHasConstantDepth) {
  const RayCaster plane(wall_at(4.0));
  const DepthCamera camera(exact_camera());
  std::mt19937_64 rng(1);
  const core::Vec3 position(1.0, 0.5, 1.0);
  const auto image = camera.render(plane, camera.world_from_camera(position, 0.0), 1.0, 3, rng);
  ASSERT_EQ(image.depth.size(), 160U * 100U);
  for (const float z : image.depth) EXPECT_NEAR(z, 3.0, 1e-4);
  // Pixel back-projection lands on the plane; the optical axis looks along +x.
  const auto centre = image.point(80, 50);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x(), 4.0, 1e-4);
  const auto upper_left = *image.point(0, 0);
  EXPECT_GT(upper_left.y(), position.y());  // image left = world +y (left of heading +x)
  EXPECT_GT(upper_left.z(), position.z());  // image top = up
}

TEST(DepthCamera, ObliquePlaneDepthMatchesGeometry) {
  const RayCaster plane(wall_at(4.0));
  const double yaw = 30.0 * std::numbers::pi / 180.0;
  const DepthCamera camera(exact_camera());
  std::mt19937_64 rng(1);
  const auto pose = camera.world_from_camera(core::Vec3::Zero(), yaw);
  const auto image = camera.render(plane, pose, 0.0, 1, rng);
  const auto& k = image.intrinsics;
  int checked = 0;
  for (int v = 0; v < k.height; v += 9) {
    for (int u = 0; u < k.width; u += 13) {
      const Eigen::Vector3d ray = k.ray(u, v);
      const Eigen::Vector3d world_ray = pose.linear() * ray;
      const double range = 4.0 / world_ray.x();
      ASSERT_GT(range, 0.0);
      EXPECT_NEAR(image.at(u, v), range * ray.z(), 2e-4) << u << "," << v;
      EXPECT_NEAR(image.point(u, v)->x(), 4.0, 2e-4);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_THROW((void)image.at(160, 0), std::out_of_range);
  agent::DepthImage short_image = image;  // a backend that filled too few values
  short_image.depth.resize(10);
  EXPECT_EQ(short_image.at(9, 0), image.at(9, 0));
  EXPECT_THROW((void)short_image.at(10, 0), std::out_of_range);
  EXPECT_THROW((void)short_image.point(0, 1), std::out_of_range);
}

// Mean and deviation of the valid depths of `image`, and the share of pixels with none.
struct DepthStats {
  double mean{0.0};
  double sd{0.0};
  double holes{0.0};
};
DepthStats stats_of(const agent::DepthImage& image) {
  double sum = 0.0;
  double sq = 0.0;
  std::size_t n = 0;
  for (const float z : image.depth) {
    if (z <= 0.0f) continue;
    sum += z;
    sq += double(z) * z;
    ++n;
  }
  const double mean = n > 0 ? sum / double(n) : 0.0;
  return {mean, n > 1 ? std::sqrt(std::max(0.0, sq / double(n) - mean * mean)) : 0.0,
          1.0 - double(n) / double(image.depth.size())};
}

TEST(DepthCamera, NoiseGrowsWithTheSquareOfDepth) {
  DepthCameraConfig c;  // sigma(z) = 5 mm + 0.0025 z^2
  c.depth_noise_quadratic = 0.0025;
  const DepthCamera camera(c);
  std::mt19937_64 rng(3);
  for (const double z : {1.0, 4.0}) {
    const RayCaster plane(wall_at(z));
    const auto s = stats_of(
        camera.render(plane, camera.world_from_camera(core::Vec3::Zero(), 0.0), 0.0, 1, rng));
    const double sigma = 0.005 + 0.0025 * z * z;
    EXPECT_NEAR(s.mean, z, 0.1 * sigma) << z;
    EXPECT_NEAR(s.sd, sigma, 0.1 * sigma) << z;
    EXPECT_EQ(s.holes, 0.0) << z;
  }
}

TEST(DepthCamera, GrazingIncidenceAndDarkPatchesGiveHoles) {
  DepthCameraConfig c = exact_camera();
  c.grazing_limit_deg = 70.0;
  const DepthCamera grazing(c);
  std::mt19937_64 rng(1);
  // Head on: no hole. A wall seen at 75-85 deg incidence (yawed 80 deg off its normal): nearly
  // every pixel is a hole, and none at 45 deg.
  const RayCaster plane(wall_at(4.0));
  const auto at_yaw = [&](const DepthCamera& cam, double yaw_deg) {
    return stats_of(cam.render(
        plane, cam.world_from_camera(core::Vec3::Zero(), yaw_deg * std::numbers::pi / 180), 0, 1,
        rng));
  };
  EXPECT_EQ(at_yaw(grazing, 0.0).holes, 0.0);
  EXPECT_EQ(at_yaw(grazing, 20.0).holes, 0.0);  // incidence at most 20 + 35 = 55 deg
  EXPECT_GT(at_yaw(grazing, 75.0).holes, 0.5);  // beyond 70 deg over most of the image
  // Dark patches: about the configured share of the surface, the same pixels in every image.
  c.grazing_limit_deg = 90.0;
  c.dark_fraction = 0.2;
  const DepthCamera dark(c);
  const auto pose = dark.world_from_camera(core::Vec3::Zero(), 0.0);
  const auto a = dark.render(plane, pose, 0, 1, rng);
  const auto b = dark.render(plane, pose, 0, 2, rng);
  EXPECT_EQ(a.depth, b.depth);  // exact camera: only the holes could differ
  EXPECT_NEAR(stats_of(a).holes, 0.2, 0.1);
}

TEST(DepthCamera, OutOfRangeIsNoReturnAndPitchTiltsTheAxis) {
  const RayCaster plane(wall_at(4.0));
  DepthCameraConfig config = exact_camera();
  config.max_range = 3.0;
  std::mt19937_64 rng(1);
  const DepthCamera short_camera(config);
  const auto empty =
      short_camera.render(plane, short_camera.world_from_camera(core::Vec3::Zero(), 0), 0, 1, rng);
  for (const float z : empty.depth) EXPECT_EQ(z, 0.0f);
  EXPECT_FALSE(empty.point(10, 10).has_value());
  config = exact_camera();
  config.pitch_deg = 20.0;
  const DepthCamera tilted(config);
  const auto axis = tilted.world_from_camera(core::Vec3::Zero(), 0).linear().col(2);
  EXPECT_NEAR(std::asin(axis.z()), 20.0 * std::numbers::pi / 180, 1e-9);
  EXPECT_NEAR(axis.y(), 0.0, 1e-12);
}

}  // namespace
}  // namespace adit::sim
