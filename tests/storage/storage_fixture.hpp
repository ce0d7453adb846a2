#pragma once

// Shared by the storage tests and benchmark: a seeded database (map, tasks, robots, mission)
// and generated progress samples.

#include "adit/core/checksum.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::storage::test {

/// A map blob of `size` deterministic bytes with its checksum.
inline core::MapBlob make_map(const std::string& id, std::uint64_t version, std::size_t size) {
  core::MapBlob b;
  b.map_id = id;
  b.version = version;
  b.format = "bt";
  b.bytes.resize(size);
  for (std::size_t i = 0; i < size; ++i) {
    b.bytes[i] = static_cast<std::uint8_t>((i * 131 + version * 7) & 0xff);
  }
  b.checksum = core::checksum64(b.bytes);
  return b;
}

/// A vertical 4 x 3 m wall ROI at x offset `x0`.
inline NewTask make_task(const std::string& map_id, const std::string& name, double x0) {
  NewTask t;
  t.map_id = map_id;
  t.name = name;
  t.roi = {{x0, 5, 0}, {x0 + 4, 5, 0}, {x0 + 4, 5, 3}, {x0, 5, 3}};
  return t;
}

/// A progress sample of a run moving along +x from `x0` at 1 m/s, one sample per 0.1 s.
inline core::ProgressSample make_sample(const std::string& robot, const std::string& assignment,
                                        std::uint64_t epoch, std::uint64_t seq, double t0,
                                        double x0) {
  core::ProgressSample s;
  s.robot_id = robot;
  s.assignment_id = assignment;
  s.epoch = epoch;
  s.seq = seq;
  s.stamp_s = t0 + 0.1 * static_cast<double>(seq);
  s.phase = core::TaskPhase::kInspecting;
  s.taking_view = true;
  s.coverage = 0.001 * static_cast<double>(seq % 1000);
  s.gsd_mm = 17.0 + 0.01 * static_cast<double>(seq % 10);
  s.pose.position = core::Vec3(x0 + 0.1 * static_cast<double>(seq), 3.0, 1.0);
  s.pose.yaw = 1.5;
  s.mode = seq % 4 == 0 ? core::TrackingMode::kAdaptive : core::TrackingMode::kGlobal;
  s.gamma_s = 0.2;
  s.viewing_distance = 2.0 + 0.01 * static_cast<double>(seq % 10);
  s.viewing_distance_error = 0.01 * static_cast<double>(seq % 10);
  s.utility = 0.7 + 0.001 * static_cast<double>(seq % 100);
  s.rmse_before = 0.3;
  s.rmse_after = 0.05;
  s.views_visited = static_cast<std::uint32_t>(seq / 10);
  s.views_planned = 12;
  s.path_length = 0.1 * static_cast<double>(seq);
  return s;
}

/// Throws std::runtime_error with `what` and the reason unless `r` is ok; returns its value.
template <typename T>
T expect_ok(const Result<T>& r, const std::string& what) {
  if (!r.ok())
    throw std::runtime_error(what + ": " + std::string(to_string(r.outcome)) + " " + r.reason);
  return r.value;
}

/// Map "mine" v1, one robot "spot-1" and `tasks` tasks; returns the task ids.
inline std::vector<std::int64_t> seed(SqliteStore& store, int tasks) {
  expect_ok(store.put_map_version({make_map("mine", 1, 4096), 0.1, {"mine.bt", std::nullopt}},
                                  "operator"),
            "map");
  core::RobotInfo robot;
  robot.robot_id = "spot-1";
  robot.software_version = "0.1.0";
  expect_ok(store.upsert_robot(robot), "robot");
  std::vector<std::int64_t> ids;
  for (int i = 0; i < tasks; ++i) {
    ids.push_back(expect_ok(
        store.add_task(make_task("mine", "wall " + std::to_string(i), 10.0 * i), "operator"),
        "task"));
  }
  return ids;
}

}  // namespace adit::storage::test
