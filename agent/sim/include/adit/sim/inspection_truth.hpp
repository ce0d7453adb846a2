#pragma once

#include "adit/agent/robot_backend.hpp"
#include "adit/core/inspection_quality.hpp"
#include "adit/sim/ray_caster.hpp"

#include <span>

namespace adit::sim {

/// Coverage at spec against the true world (METHOD.md §6): from each camera pose of `views`
/// (those the agent took, core::InspectionQuality::views), one exact ray per pixel of
/// `intrinsics` (but those within core::kCoverageNormalSpan of the border) into `world` (no noise),
/// each hit judged with its true range and the true normal of the triangle hit, on the same cells
/// and spec as the agent's estimate. Hits outside [min_range, max_range] are no return, as the
/// camera's. Throws std::invalid_argument for an invalid spec or intrinsics without a positive size
/// and focal length. Pure; thread-safe.
[[nodiscard]] core::InspectionQuality true_inspection_quality(
    const RayCaster& world, const core::Polygon& roi, const core::CameraModel& camera,
    const agent::CameraIntrinsics& intrinsics, std::span<const core::ViewQuality> views,
    const core::CoverageSpec& spec = {});

}  // namespace adit::sim
