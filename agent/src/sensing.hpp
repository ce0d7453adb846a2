#pragma once

#include "adit/agent/robot_backend.hpp"
#include "adit/core/utility.hpp"

namespace adit::agent::internal {

/// Viewing distance of an image, m: the median depth of the valid pixels in the central
/// window (a fifth of the width and height) - the distance along the optical axis to the
/// surface the camera looks at. NaN when that window has no valid pixel.
[[nodiscard]] double central_depth(const DepthImage& image);

}  // namespace adit::agent::internal
