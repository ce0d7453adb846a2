#include "adit/sim/mesh.hpp"
#include "adit/sim/ray_caster.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

namespace adit::sim {
namespace {

// A closed 10 x 6 x 4 m room; rays from inside hit its inner faces.
const Eigen::AlignedBox3d kRoom(core::Vec3(0, 0, 0), core::Vec3(10, 6, 4));

// Exact distance from an interior point to the room's boundary along unit `d`.
double room_distance(const core::Vec3& o, const core::Vec3& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-12) t = std::min(t, (kRoom.max()[a] - o[a]) / d[a]);
    if (d[a] < -1e-12) t = std::min(t, (kRoom.min()[a] - o[a]) / d[a]);
  }
  return t;
}

TEST(RayCaster, HitsAxisAlignedWallsAtExactDistances) {
  const RayCaster caster(make_box(kRoom));
  EXPECT_EQ(caster.triangle_count(), 12U);
  const core::Vec3 o(2, 3, 1);
  EXPECT_NEAR(*caster.cast(o, core::Vec3::UnitX(), 50), 8.0, 1e-4);
  EXPECT_NEAR(*caster.cast(o, -core::Vec3::UnitY(), 50), 3.0, 1e-4);
  EXPECT_NEAR(*caster.cast(o, -core::Vec3::UnitZ(), 50), 1.0, 1e-4);
  EXPECT_NEAR(*caster.cast(o, core::Vec3(1, 1, 0).normalized(), 50), 3.0 * std::sqrt(2.0), 1e-4);
  EXPECT_FALSE(caster.cast(o, core::Vec3::UnitX(), 7.9).has_value());
}

TEST(RayCaster, AHitGivesTheDistanceAndTheNormalFacingTheRay) {
  const RayCaster caster(make_box(kRoom));
  const core::Vec3 o(2, 3, 1);
  const auto wall = caster.hit(o, core::Vec3::UnitX(), 50);
  ASSERT_TRUE(wall);
  EXPECT_NEAR(wall->distance, 8.0, 1e-4);
  EXPECT_NEAR((wall->normal - (-core::Vec3::UnitX())).norm(), 0.0, 1e-6);
  const auto floor = caster.hit(o, core::Vec3(1, 0, -1).normalized(), 50);
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->distance, std::sqrt(2.0), 1e-4);
  EXPECT_NEAR((floor->normal - core::Vec3::UnitZ()).norm(), 0.0, 1e-6);
  EXPECT_FALSE(caster.hit(o, core::Vec3::UnitX(), 7.9));
}

TEST(RayCaster, RandomRaysSingleAndPacketMatchAnalyticRoom) {
  const RayCaster caster(make_box(kRoom));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const core::Vec3 o(10 * u(rng), 6 * u(rng), 4 * u(rng));
    std::vector<Eigen::Vector3f> dirs;
    for (int i = 0; i < 50; ++i)
      dirs.push_back(Eigen::Vector3f(n(rng), n(rng), n(rng)).normalized());
    std::vector<float> ranges(dirs.size());
    caster.cast_many(o, dirs, 100.0, ranges);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const core::Vec3 d = dirs[i].cast<double>();
      const double expected = room_distance(o, d);
      EXPECT_NEAR(ranges[i], expected, 1e-4);
      EXPECT_NEAR(*caster.cast(o, d, 100.0), expected, 1e-4);
    }
  }
}

TEST(RayCaster, PacketMissesAreInfiniteAndSizesMustMatch) {
  const RayCaster caster(make_box(kRoom));
  const std::vector<Eigen::Vector3f> dirs(17, Eigen::Vector3f::UnitX());
  std::vector<float> ranges(17);
  caster.cast_many(core::Vec3(2, 3, 1), dirs, 5.0, ranges);
  for (const float r : ranges) EXPECT_TRUE(std::isinf(r));
  std::vector<float> short_ranges(3);
  EXPECT_THROW(caster.cast_many(core::Vec3(2, 3, 1), dirs, 5.0, short_ranges),
               std::invalid_argument);
}

TEST(RayCaster, DistanceToNearestSurface) {
  const RayCaster caster(make_box(kRoom));
  EXPECT_NEAR(caster.distance(core::Vec3(2, 3, 1), 10.0), 1.0, 1e-4);
  EXPECT_NEAR(caster.distance(core::Vec3(5, 3, 2), 10.0), 2.0, 1e-4);
  EXPECT_NEAR(caster.distance(core::Vec3(5, 3, 2), 0.5), 0.5, 1e-12);  // capped
  // Outside the room, nearest to an edge: distance to the edge line.
  EXPECT_NEAR(caster.distance(core::Vec3(11, 7, 2), 10.0), std::sqrt(2.0), 1e-4);
}

TEST(RayCaster, RejectsEmptyOrBrokenMesh) {
  EXPECT_THROW(RayCaster(TriangleMesh{}), std::invalid_argument);
  TriangleMesh bad = make_box(kRoom);
  bad.triangles.push_back({0, 1, 99});
  EXPECT_THROW((RayCaster(bad)), std::invalid_argument);
}

TEST(Mesh, ObjRoundTripKeepsGeometry) {
  const test::TempDir dir;
  TriangleMesh mesh = make_box(kRoom);
  mesh.append(make_oriented_box(core::Vec3(3, 3, 1), core::Vec3(0.5, 1, 1), 0.3));
  write_obj(mesh, dir / "m.obj");
  const TriangleMesh back = read_obj(dir / "m.obj");
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.triangles, mesh.triangles);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    EXPECT_LT((back.vertices[i] - mesh.vertices[i]).norm(), 1e-6);
  }
  EXPECT_NEAR(back.area(), 2 * (60 + 40 + 24) + 2 * (2 + 2 + 4), 1e-6);
}

TEST(Mesh, ReadObjAcceptsPolygonsAndSlashFormsAndNamesBadLines) {
  const test::TempDir dir;
  {
    std::ofstream(dir / "quad.obj") << "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                    << "vn 0 0 1\nf 1//1 2//1 3//1 -1//1\n";
  }
  const TriangleMesh quad = read_obj(dir / "quad.obj");
  EXPECT_EQ(quad.triangles.size(), 2U);
  EXPECT_NEAR(quad.area(), 1.0, 1e-12);
  { std::ofstream(dir / "bad.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 7\n"; }
  try {
    (void)read_obj(dir / "bad.obj");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "nan.obj") << "v 0 0 nan\n"; }
  EXPECT_THROW((void)read_obj(dir / "nan.obj"), std::invalid_argument);
  EXPECT_THROW((void)read_obj(dir / "missing.obj"), std::runtime_error);
}

}  // namespace
}  // namespace adit::sim
