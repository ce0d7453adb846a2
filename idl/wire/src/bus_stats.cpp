#include "adit/wire/bus.hpp"

#include <array>
#include <string>
#include <utility>

namespace adit::wire {

std::uint64_t RejectedSamples::total() const {
  return robot_info + robot_state + assignment + progress + task_result + command + command_ack +
         map_chunk + map_request + observed_map_chunk;
}

std::string describe_rejections(const BusStats& stats) {
  const RejectedSamples& r = stats.rejected;
  const std::array<std::pair<const char*, std::uint64_t>, 10> topics{{
      {"robot_info", r.robot_info},
      {"robot_state", r.robot_state},
      {"assignment", r.assignment},
      {"progress", r.progress},
      {"task_result", r.task_result},
      {"command", r.command},
      {"command_ack", r.command_ack},
      {"map_chunk", r.map_chunk},
      {"map_request", r.map_request},
      {"observed_map_chunk", r.observed_map_chunk},
  }};
  std::string detail;
  for (const auto& [name, n] : topics) {
    if (n > 0) detail += (detail.empty() ? "" : ", ") + std::string(name) + " " + std::to_string(n);
  }
  std::string line = "rejected received samples: " + std::to_string(r.total());
  if (!detail.empty()) line += " (" + detail + ")";
  return line + "; duplicate robot ids: " + std::to_string(stats.duplicate_robot_ids);
}

}  // namespace adit::wire
