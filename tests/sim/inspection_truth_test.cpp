// Coverage at spec against the true world (sim::true_inspection_quality), and the agent's
// estimate from the simulator's depth images of the same poses within a point of it.

#include "adit/sim/inspection_truth.hpp"
#include "adit/sim/mesh.hpp"
#include "adit/sim/sensors.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace adit::sim {
namespace {

// A 10 x 6 x 4 m room; the ROI is a 2 x 1.2 m rectangle on its wall x = 10, facing -x.
const Eigen::AlignedBox3d kRoom(core::Vec3(0, 0, 0), core::Vec3(10, 6, 4));
const core::Polygon kRoi({{10, 4, 0.9}, {10, 2, 0.9}, {10, 2, 2.1}, {10, 4, 2.1}});

core::ViewQuality view_from(const DepthCamera& camera, double x) {
  core::ViewQuality v;
  v.world_from_camera = camera.world_from_camera({x, 3, 1.5}, 0.0);  // looking along +x
  return v;
}

TEST(InspectionTruth, SeesTheRoiAtDViewAndNotFromTooFar) {
  const RayCaster world(make_box(kRoom));
  const DepthCamera camera(DepthCameraConfig{});
  const std::vector<core::ViewQuality> near{view_from(camera, 8.0)};
  const auto at_spec =
      true_inspection_quality(world, kRoi, core::CameraModel{}, camera.config().intrinsics(), near);
  EXPECT_GE(at_spec.coverage(), 0.99);
  ASSERT_EQ(at_spec.views().size(), 1U);
  const std::vector<core::ViewQuality> far{view_from(camera, 6.7)};
  EXPECT_EQ(
      true_inspection_quality(world, kRoi, core::CameraModel{}, camera.config().intrinsics(), far)
          .coverage(),
      0.0);
  agent::CameraIntrinsics none;
  EXPECT_THROW((void)true_inspection_quality(world, kRoi, core::CameraModel{}, none, near),
               std::invalid_argument);
}

TEST(InspectionTruth, TheAgentsEstimateFromNoisyImagesMatchesIt) {
  // Half views along the wall at d_view and one too far: the estimate from 5 mm noisy depth
  // images of the same poses within a point of the truth.
  const RayCaster world(make_box(kRoom));
  const DepthCamera camera(DepthCameraConfig{});
  std::mt19937_64 rng(7);
  core::InspectionQuality estimate(kRoi, core::CameraModel{});
  for (const auto& [x, y] : {std::pair{8.0, 1.6}, {8.0, 2.0}, {6.7, 3.6}}) {
    const auto pose = camera.world_from_camera({x, y, 1.5}, 0.0);
    (void)estimate.add_image(camera.render(world, pose, 0.0, 1, rng).to_core(), pose,
                             camera.config().max_range, 0.0);
  }
  const auto truth = true_inspection_quality(world, kRoi, core::CameraModel{},
                                             camera.config().intrinsics(), estimate.views());
  EXPECT_GT(truth.coverage(), 0.5);
  EXPECT_LT(truth.coverage(), 0.99);
  EXPECT_NEAR(estimate.coverage(), truth.coverage(), 0.01);
  EXPECT_EQ(truth.views().back().coverage, 0.0) << "the far view";
  EXPECT_NEAR(estimate.views()[0].gsd_mm, truth.views()[0].gsd_mm, 0.5);
}

}  // namespace
}  // namespace adit::sim
