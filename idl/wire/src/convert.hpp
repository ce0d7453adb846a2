#pragma once

// The one place converting between IDL types (adit::msg, generated) and core types.
// to_idl() throws std::invalid_argument when a record does not fit the wire (check_fits);
// from_idl() throws std::invalid_argument for a sample no valid record produces (an unknown
// enum value, a camera model out of range, a record failing its core validate(): a NaN
// stamp, an epoch over core::kMaxCounter, ...): the bus counts it as rejected and no handler
// sees it.

#include "adit/core/mission.hpp"
#include "adit/wire/bus.hpp"
#include "adit/wire/map_transfer.hpp"
#include "adit_msg.h"

namespace adit::wire::internal {

[[nodiscard]] msg::RobotInfo to_idl(const core::RobotInfo& v);
[[nodiscard]] msg::RobotState to_idl(const core::RobotState& v);
[[nodiscard]] msg::Assignment to_idl(const core::Assignment& v);
[[nodiscard]] msg::Progress to_idl(const core::ProgressSample& v);
[[nodiscard]] msg::TaskResult to_idl(const core::TaskResult& v);
[[nodiscard]] msg::Command to_idl(const core::Command& v);
[[nodiscard]] msg::CommandAck to_idl(const core::CommandAck& v);
[[nodiscard]] msg::MapChunk to_idl(const MapChunk& v);
[[nodiscard]] msg::MapRequest to_idl(const MapRequest& v);

[[nodiscard]] core::RobotInfo from_idl(const msg::RobotInfo& v);
[[nodiscard]] core::RobotState from_idl(const msg::RobotState& v);
[[nodiscard]] core::Assignment from_idl(const msg::Assignment& v);
[[nodiscard]] core::ProgressSample from_idl(const msg::Progress& v);
[[nodiscard]] core::TaskResult from_idl(const msg::TaskResult& v);
[[nodiscard]] core::Command from_idl(const msg::Command& v);
[[nodiscard]] core::CommandAck from_idl(const msg::CommandAck& v);
/// Moves the bytes out of `v` (the one copy of a received chunk is the assembler's).
[[nodiscard]] MapChunk from_idl(msg::MapChunk&& v);
[[nodiscard]] MapRequest from_idl(const msg::MapRequest& v);

}  // namespace adit::wire::internal
