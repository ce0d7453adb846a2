#pragma once

// The mission history the storage and API benchmarks query: 1,000 missions x 20 tasks with
// 100 progress samples per run, 2 million progress rows in all. Building it takes a while;
// when ADIT_BENCH_DB names a file the database is kept there and reused by later runs.

#include "adit/storage/sqlite_store.hpp"
#include "storage_fixture.hpp"
#include "test_support.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::storage::bench {

inline constexpr int kMissions = 1000;
inline constexpr int kTasksPerMission = 20;
inline constexpr int kTasks = 200;          // each task is run by 100 missions
inline constexpr int kSamplesPerRun = 100;  // 1000 x 20 x 100 = 2,000,000 progress rows
inline constexpr int kRunsPerTask = kMissions * kTasksPerMission / kTasks;
inline constexpr double kMissionSpacing_s = 3600.0;
inline constexpr double kRunSpacing_s = 20.0;
/// Task i's runs move along +x from 10 i m at y = 3, z = 1: the inspected line is
/// x in [0, kLineLength_m).
inline constexpr double kLineLength_m = 10.0 * kTasks;

/// Start of the run of task slot `slot` in mission `mission`, s.
inline double run_start(int mission, int slot) {
  return 1.7e9 + mission * kMissionSpacing_s + slot * kRunSpacing_s;
}

/// The history database, open. With ADIT_BENCH_DB set it is that file: reused when it
/// exists (it must be a database this benchmark built), else built there (via
/// "<file>.partial", renamed when complete); without it, built in a temporary folder.
/// Not thread-safe to construct; the store is (SqliteStore).
class HistoryDb {
 public:
  explicit HistoryDb(std::size_t read_connections = StoreOptions{}.read_connections) {
    const char* env = std::getenv("ADIT_BENCH_DB");
    const auto t0 = Clock::now();
    if (env != nullptr && *env != '\0') {
      path_ = env;
      if (std::filesystem::exists(path_)) {
        std::printf("history db: reusing %s (ADIT_BENCH_DB)\n", path_.c_str());
      } else {
        auto partial = path_;
        partial += ".partial";
        remove_database(partial);
        build(partial);
        std::filesystem::rename(partial, path_);
      }
    } else {
      temp_.emplace();
      path_ = *temp_ / "history.db";
      build(path_);
    }
    size_bytes_ = std::filesystem::file_size(path_);
    const auto t1 = Clock::now();
    StoreOptions options;
    options.path = path_;
    options.read_connections = read_connections;
    store_ = std::make_unique<SqliteStore>(options);  // includes PRAGMA integrity_check
    const auto t2 = Clock::now();
    for (const auto& t : store_->tasks({0, Page::kMaxLimit}).items) tasks_.push_back(t.id);
    if (tasks_.size() != static_cast<std::size_t>(kTasks) ||
        store_->task_runs(tasks_.back(), {0, Page::kMaxLimit}).items.size() !=
            static_cast<std::size_t>(kRunsPerTask)) {
      throw std::runtime_error(path_.string() + " is not the history database of the benchmarks (" +
                               std::to_string(kTasks) + " tasks of " +
                               std::to_string(kRunsPerTask) + " runs each); remove it to rebuild");
    }
    std::printf(
        "history db: %d missions x %d tasks, %d progress rows, %.1f MiB, ready in %.1f s, "
        "opened (integrity_check) in %.2f s\n",
        kMissions, kTasksPerMission, kMissions * kTasksPerMission * kSamplesPerRun,
        static_cast<double>(size_bytes_) / (1 << 20),
        std::chrono::duration<double>(t1 - t0).count(),
        std::chrono::duration<double>(t2 - t1).count());
  }

  /// The open store (read_connections as constructed).
  [[nodiscard]] const SqliteStore& store() const { return *store_; }
  /// Every task id, kTasks of them.
  [[nodiscard]] const std::vector<std::int64_t>& tasks() const { return tasks_; }
  /// Size of the database file, bytes.
  [[nodiscard]] std::uintmax_t size_bytes() const { return size_bytes_; }

 private:
  using Clock = std::chrono::steady_clock;

  static void remove_database(const std::filesystem::path& path) {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      auto p = path;
      p += suffix;
      std::filesystem::remove(p);
    }
  }

  // The assignment of task slot `slot` in mission `mission`: "m<mission>-<slot>".
  static std::string run_id(int mission, int slot) {
    std::string id = "m";
    id += std::to_string(mission);
    id += '-';
    id += std::to_string(slot);
    return id;
  }

  // Writes the whole history into a new database at `path` and closes it (the WAL
  // checkpointed into the file).
  static void build(const std::filesystem::path& path) {
    SqliteStore store(path);
    const auto tasks = test::seed(store, kTasks);
    std::vector<core::ProgressSample> batch;
    for (int m = 0; m < kMissions; ++m) {
      const int first = (m % (kTasks / kTasksPerMission)) * kTasksPerMission;
      const std::vector<std::int64_t> ids(tasks.begin() + first,
                                          tasks.begin() + first + kTasksPerMission);
      const auto mission =
          test::expect_ok(store.create_mission({"routine", "mine", 1, ids, "bench"}, "bench"), "m");
      batch.clear();
      for (int k = 0; k < kTasksPerMission; ++k) {
        const std::string id = run_id(m, k);
        test::expect_ok(
            store.create_assignment(
                {id, mission, ids[static_cast<std::size_t>(k)], "spot-1", 1, k, 10.0 * k}, "bench"),
            id);
        for (int i = 0; i < kSamplesPerRun; ++i) {
          batch.push_back(test::make_sample("spot-1", id, 1, static_cast<std::uint64_t>(i),
                                            run_start(m, k), 10.0 * (first + k)));
        }
      }
      if (store.append_progress(batch).stored != batch.size()) {
        throw std::runtime_error("history db: progress rows of mission " + std::to_string(m) +
                                 " were not stored");
      }
      for (int k = 0; k < kTasksPerMission; ++k) {
        core::TaskResult r;
        r.robot_id = "spot-1";
        r.assignment_id = run_id(m, k);
        r.epoch = 1;
        r.task_id = ids[static_cast<std::size_t>(k)];
        r.status =
            (m + k) % 17 == 0 ? core::ResultStatus::kUnreachable : core::ResultStatus::kCompleted;
        r.duration_s = 10.0;
        r.mean_utility = 0.7;
        r.min_utility = 0.5;
        test::expect_ok(store.record_result(r), r.assignment_id);
      }
    }
  }

  std::optional<adit::test::TempDir> temp_;
  std::filesystem::path path_;
  std::unique_ptr<SqliteStore> store_;
  std::vector<std::int64_t> tasks_;
  std::uintmax_t size_bytes_{0};
};

}  // namespace adit::storage::bench
