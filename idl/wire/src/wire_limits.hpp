#pragma once

// The bounds of the IDL (idl/*.idl) as checks on core records, applied by every Bus
// implementation before publishing so InMemoryBus refuses exactly what DdsBus refuses.

#include "adit/core/mission.hpp"

#include <cstddef>

namespace adit::wire::internal {

inline constexpr std::size_t kIdBound = 64;      ///< string<64>
inline constexpr std::size_t kTextBound = 1024;  ///< string<1024>
inline constexpr std::size_t kFormatBound = 16;  ///< string<16>
inline constexpr std::size_t kMaxRoiVertices = 256;
inline constexpr std::size_t kMaxViewPoses = 4096;
inline constexpr std::size_t kMaxDroppedViews = 4096;  ///< sequence<DroppedView, 4096>
inline constexpr std::size_t kDetailBound = 256;       ///< DroppedView.detail string<256>

/// Each throws std::invalid_argument naming the field that does not fit and its bound.
void check_fits(const core::RobotInfo& v);
void check_fits(const core::RobotState& v);
void check_fits(const core::Assignment& v);
void check_fits(const core::ProgressSample& v);
void check_fits(const core::TaskResult& v);
/// Throws std::invalid_argument when a result lists more than kMaxDroppedViews dropped views.
void check_dropped_views_fit(std::size_t entries);
void check_fits(const core::Command& v);
void check_fits(const core::CommandAck& v);

}  // namespace adit::wire::internal
