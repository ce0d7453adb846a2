#include "sensing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace adit::agent::internal {

double central_depth(const DepthImage& image) {
  const int w = image.intrinsics.width;
  const int h = image.intrinsics.height;
  const int half_w = std::max(1, w / 10);
  const int half_h = std::max(1, h / 10);
  std::vector<float> values;
  for (int v = std::max(0, h / 2 - half_h); v < std::min(h, h / 2 + half_h); ++v) {
    for (int u = std::max(0, w / 2 - half_w); u < std::min(w, w / 2 + half_w); ++u) {
      const float d = image.depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                                  static_cast<std::size_t>(u)];
      if (std::isfinite(d) && d > 0.0F) values.push_back(d);
    }
  }
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace adit::agent::internal
