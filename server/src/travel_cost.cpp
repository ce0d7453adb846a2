#include "adit/server/travel_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

namespace adit::server {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<core::PlatformKind, 2> kPlatforms{core::PlatformKind::kGround,
                                                       core::PlatformKind::kAerial};

std::size_t index_of(core::PlatformKind kind) { return static_cast<std::size_t>(kind); }

bool finite(const core::Vec3& v) { return v.allFinite(); }

std::optional<double> value(double metres) {
  return std::isfinite(metres) ? std::optional<double>(metres) : std::nullopt;
}

// Distances in metres as a dense row, +inf where unreachable.
std::vector<double> row_of(const std::vector<std::optional<double>>& d) {
  std::vector<double> out(d.size(), kInf);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i]) out[i] = *d[i];
  }
  return out;
}

}  // namespace

void PlanningRobot::validate() const {
  const std::string who = "planning robot '" + id + "' ";
  if (id.empty()) throw std::invalid_argument("planning robot id must not be empty");
  if (!std::isfinite(speed_mps) || speed_mps <= 0.0) {
    throw std::invalid_argument(who + "speed_mps must be finite and > 0, got " +
                                std::to_string(speed_mps));
  }
  if (!finite(position)) throw std::invalid_argument(who + "position must be finite");
  if (!finite(home)) throw std::invalid_argument(who + "home must be finite");
  if (!std::isfinite(battery) || battery < 0.0 || battery > 1.0) {
    throw std::invalid_argument(who + "battery must be in [0, 1], got " + std::to_string(battery));
  }
  try {
    energy.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(who + e.what());
  }
}

void PlanningTask::validate() const {
  const std::string who = "planning task " + std::to_string(id) + " ";
  if (!std::isfinite(priority)) throw std::invalid_argument(who + "priority must be finite");
  for (const core::PlatformKind kind : kPlatforms) {
    const auto& g = geometry[index_of(kind)];
    if (!g) continue;
    const std::string where = who + "geometry (" + std::string(core::to_string(kind)) + ") ";
    if (!finite(g->entry) || !finite(g->exit)) {
      throw std::invalid_argument(where + "entry and exit must be finite");
    }
    if (!std::isfinite(g->length_m) || g->length_m < 0.0) {
      throw std::invalid_argument(where + "length_m must be finite and >= 0, got " +
                                  std::to_string(g->length_m));
    }
    if (!std::isfinite(g->duration_s) || g->duration_s < 0.0) {
      throw std::invalid_argument(where + "duration_s must be finite and >= 0, got " +
                                  std::to_string(g->duration_s));
    }
  }
}

const TaskGeometry* PlanningTask::for_platform(core::PlatformKind kind) const {
  if (platform && *platform != kind) return nullptr;
  const auto& g = geometry[index_of(kind)];
  return g ? &*g : nullptr;
}

double PlanningTask::base_duration_s() const {
  double best = kInf;
  for (const core::PlatformKind kind : kPlatforms) {
    if (const TaskGeometry* g = for_platform(kind)) best = std::min(best, g->duration_s);
  }
  return std::isfinite(best) ? best : 0.0;
}

std::optional<mapping::Anchor> anchor_near(const mapping::PathwayGraph& graph,
                                           const core::Vec3& p) {
  if (auto a = graph.anchor(p)) return a;
  // A server graph is built over a coarsened map (Site): a pose near a floor or wall may lie in
  // a coarse voxel that is not valid. The nearest valid point within kAnchorReach is taken
  // instead, nearest offsets first (a lattice of kAnchorStep), so the distance is off by at
  // most that much.
  static const std::vector<core::Vec3> offsets = [] {
    std::vector<core::Vec3> out;
    const int n = static_cast<int>(std::round(kAnchorReach / kAnchorStep));
    for (int i = -n; i <= n; ++i) {
      for (int j = -n; j <= n; ++j) {
        for (int k = -n; k <= n; ++k) {
          const core::Vec3 d(i * kAnchorStep, j * kAnchorStep, k * kAnchorStep);
          if (d.norm() > 0.0 && d.norm() <= kAnchorReach + 1e-9) out.push_back(d);
        }
      }
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const core::Vec3& a, const core::Vec3& b) { return a.norm() < b.norm(); });
    return out;
  }();
  for (const core::Vec3& d : offsets) {
    if (auto a = graph.anchor(p + d)) return a;
  }
  return std::nullopt;
}

// ---- TaskAnchorCache -------------------------------------------------------------------------

TaskAnchorCache::TaskAnchorCache(const GraphFor& graph_for) {
  for (const core::PlatformKind kind : kPlatforms) {
    platforms_[index_of(kind)].graph = graph_for ? graph_for(kind) : nullptr;
  }
}

const mapping::PathwayGraph* TaskAnchorCache::graph(core::PlatformKind kind) const {
  return platforms_[index_of(kind)].graph;
}

std::vector<std::size_t> TaskAnchorCache::slots(core::PlatformKind kind,
                                                const std::vector<Wanted>& wanted) const {
  Platform& p = platforms_[index_of(kind)];
  std::vector<std::size_t> out(wanted.size(), 0);
  std::vector<std::size_t> missing;  // indices into wanted
  {
    const std::shared_lock lock(mutex_);
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const auto it = p.live.find(wanted[i].task_id);
      if (it != p.live.end() && p.slots[it->second].entry_at == wanted[i].entry &&
          p.slots[it->second].exit_at == wanted[i].exit) {
        out[i] = it->second;
      } else {
        missing.push_back(i);
      }
    }
  }
  if (missing.empty()) return out;
  // Anchored with no lock held (the expensive part); another thread may add the same task
  // meanwhile, and whichever is stored last is kept (both are the same anchors).
  std::vector<std::pair<std::optional<mapping::Anchor>, std::optional<mapping::Anchor>>> anchored;
  anchored.reserve(missing.size());
  for (const std::size_t i : missing) {
    auto entry = anchor_near(*p.graph, wanted[i].entry);
    auto exit = wanted[i].exit == wanted[i].entry ? entry : anchor_near(*p.graph, wanted[i].exit);
    anchored.emplace_back(std::move(entry), std::move(exit));
  }
  const std::unique_lock lock(mutex_);
  for (std::size_t k = 0; k < missing.size(); ++k) {
    const Wanted& w = wanted[missing[k]];
    const auto it = p.live.find(w.task_id);
    if (it != p.live.end()) {
      if (p.slots[it->second].entry_at == w.entry && p.slots[it->second].exit_at == w.exit) {
        out[missing[k]] = it->second;  // added by another thread since
        continue;
      }
      p.rows[it->second].reset();  // its old plan's (the slot stays, for rankings holding it)
    }
    const std::size_t slot = p.slots.size();
    p.slots.push_back({w.task_id, w.entry, w.exit});
    p.entries.push_back(std::move(anchored[k].first));
    p.exits.push_back(std::move(anchored[k].second));
    p.rows.emplace_back();
    p.live[w.task_id] = slot;
    out[missing[k]] = slot;
  }
  return out;
}

void TaskAnchorCache::anchors_of(core::PlatformKind kind, const std::vector<std::size_t>& slots,
                                 const std::vector<std::size_t>& at,
                                 std::vector<std::optional<mapping::Anchor>>& ends) const {
  const Platform& p = platforms_[index_of(kind)];
  const std::size_t n = ends.size() / 2;
  const std::shared_lock lock(mutex_);
  for (std::size_t k = 0; k < slots.size(); ++k) {
    ends[at[k]] = p.entries[slots[k]];
    ends[n + at[k]] = p.exits[slots[k]];
  }
}

std::shared_ptr<const std::vector<double>> TaskAnchorCache::home_row(core::PlatformKind kind,
                                                                     const core::Vec3& home,
                                                                     std::size_t cover) const {
  Platform& p = platforms_[index_of(kind)];
  if (p.graph == nullptr) return nullptr;
  const HomeKey key{home.x(), home.y(), home.z()};
  std::optional<mapping::Anchor> at;
  bool known = false;
  {
    const std::shared_lock lock(mutex_);
    if (const auto it = p.homes.find(key); it != p.homes.end()) {
      if (!it->second.anchor) return nullptr;
      if (it->second.row && it->second.row->size() >= cover) return it->second.row;
      at = it->second.anchor;
      known = true;
    }
  }
  if (!known) at = anchor_near(*p.graph, home);
  std::shared_ptr<const std::vector<double>> computed;
  if (at) {
    const std::shared_lock lock(mutex_);  // as row(): the exits are not moved meanwhile
    computed =
        std::make_shared<const std::vector<double>>(row_of(p.graph->distances_from(*at, p.exits)));
  }
  const std::unique_lock lock(mutex_);
  if (p.homes.size() >= kMaxHomes && p.homes.find(key) == p.homes.end()) p.homes.clear();
  Home& kept = p.homes[key];
  kept.anchor = std::move(at);
  if (computed && (!kept.row || kept.row->size() < computed->size())) kept.row = computed;
  return computed;
}

std::shared_ptr<const std::vector<double>> TaskAnchorCache::row(core::PlatformKind kind,
                                                                std::size_t slot,
                                                                std::size_t cover) const {
  Platform& p = platforms_[index_of(kind)];
  std::shared_ptr<const std::vector<double>> computed;
  {
    const std::shared_lock lock(mutex_);
    const auto& kept = p.rows[slot];
    if (kept && kept->size() >= cover) return kept;
    // The search runs under the shared lock: the entries it reads are not moved meanwhile.
    computed = std::make_shared<const std::vector<double>>(
        row_of(p.graph->distances_from(*p.exits[slot], p.entries)));
  }
  const std::unique_lock lock(mutex_);
  ++rows_computed_;
  auto& kept = p.rows[slot];
  if (!kept || kept->size() < computed->size()) kept = computed;
  return computed;
}

void TaskAnchorCache::warm(std::int64_t task_id, core::PlatformKind kind, const core::Vec3& entry,
                           const core::Vec3& exit) const {
  if (graph(kind) == nullptr) return;
  static_cast<void>(slots(kind, {{task_id, entry, exit}}));
}

void TaskAnchorCache::forget(std::int64_t task_id) const {
  const std::unique_lock lock(mutex_);
  for (Platform& p : platforms_) {
    const auto it = p.live.find(task_id);
    if (it == p.live.end()) continue;
    p.rows[it->second].reset();  // the slot stays, for rankings holding it
    p.live.erase(it);
  }
}

std::size_t TaskAnchorCache::size() const {
  const std::shared_lock lock(mutex_);
  return platforms_[0].live.size() + platforms_[1].live.size();
}

std::size_t TaskAnchorCache::anchored() const {
  const std::shared_lock lock(mutex_);
  return platforms_[0].slots.size() + platforms_[1].slots.size();
}

std::size_t TaskAnchorCache::rows_computed() const {
  const std::shared_lock lock(mutex_);
  return rows_computed_;
}

// ---- TaskAnchors -----------------------------------------------------------------------------

TaskAnchors::TaskAnchors(std::vector<PlanningTask> tasks, const GraphFor& graph_for)
    : tasks_(std::move(tasks)) {
  prepare(graph_for);
  for (const core::PlatformKind kind : kPlatforms) {
    PerPlatform& p = platforms_[index_of(kind)];
    if (p.graph == nullptr) continue;
    for (std::size_t t = 0; t < tasks_.size(); ++t) {
      const TaskGeometry* g = tasks_[t].for_platform(kind);
      if (g == nullptr) continue;
      const std::size_t n = tasks_.size();
      p.ends[t] = anchor_near(*p.graph, g->entry);
      p.ends[n + t] = g->exit == g->entry ? p.ends[t] : anchor_near(*p.graph, g->exit);
    }
  }
}

TaskAnchors::TaskAnchors(std::vector<PlanningTask> tasks, const TaskAnchorCache& cache,
                         std::array<bool, 2> platforms)
    : tasks_(std::move(tasks)), cache_(&cache) {
  prepare([&](core::PlatformKind kind) {
    return platforms[index_of(kind)] ? cache.graph(kind) : nullptr;
  });
  for (const core::PlatformKind kind : kPlatforms) {
    PerPlatform& p = platforms_[index_of(kind)];
    p.slot.assign(tasks_.size(), kNoSlot);
    if (p.graph == nullptr) continue;
    std::vector<std::size_t> which;  // tasks with a plan on `kind`
    std::vector<TaskAnchorCache::Wanted> wanted;
    for (std::size_t t = 0; t < tasks_.size(); ++t) {
      const TaskGeometry* g = tasks_[t].for_platform(kind);
      if (g == nullptr) continue;
      which.push_back(t);
      wanted.push_back({tasks_[t].id, g->entry, g->exit});
    }
    const std::vector<std::size_t> slots = cache.slots(kind, wanted);
    cache.anchors_of(kind, slots, which, p.ends);
    for (std::size_t k = 0; k < which.size(); ++k) {
      p.slot[which[k]] = slots[k];
      p.cover = std::max(p.cover, slots[k] + 1);
    }
  }
}

void TaskAnchors::prepare(const GraphFor& graph_for) {
  for (const PlanningTask& t : tasks_) t.validate();
  for (const core::PlatformKind kind : kPlatforms) {
    PerPlatform& p = platforms_[index_of(kind)];
    p.ends.resize(2 * tasks_.size());
    p.extra_s.assign(tasks_.size(), 0.0);
    p.rows.resize(tasks_.size());
    p.graph = graph_for ? graph_for(kind) : nullptr;
    if (p.graph == nullptr) continue;
    for (std::size_t t = 0; t < tasks_.size(); ++t) {
      const TaskGeometry* g = tasks_[t].for_platform(kind);
      if (g != nullptr) p.extra_s[t] = std::max(0.0, g->duration_s - tasks_[t].base_duration_s());
    }
  }
}

const mapping::PathwayGraph* TaskAnchors::graph(core::PlatformKind kind) const {
  return platforms_[index_of(kind)].graph;
}

std::span<const std::optional<mapping::Anchor>> TaskAnchors::entry(core::PlatformKind kind) const {
  return ends(kind).first(tasks_.size());
}

std::span<const std::optional<mapping::Anchor>> TaskAnchors::exit(core::PlatformKind kind) const {
  return ends(kind).last(tasks_.size());
}

std::span<const std::optional<mapping::Anchor>> TaskAnchors::ends(core::PlatformKind kind) const {
  return platforms_[index_of(kind)].ends;
}

std::optional<std::vector<double>> TaskAnchors::home_row(core::PlatformKind kind,
                                                         const core::Vec3& home) const {
  const PerPlatform& p = platforms_[index_of(kind)];
  if (cache_ == nullptr || p.graph == nullptr) return std::nullopt;
  const auto over_slots = cache_->home_row(kind, home, p.cover);
  if (!over_slots) return std::nullopt;
  std::vector<double> out(tasks_.size(), kInf);
  for (std::size_t t = 0; t < tasks_.size(); ++t) {
    if (p.slot[t] != kNoSlot) out[t] = (*over_slots)[p.slot[t]];
  }
  return out;
}

const std::vector<double>& TaskAnchors::extra_s(core::PlatformKind kind) const {
  return platforms_[index_of(kind)].extra_s;
}

std::size_t TaskAnchors::rows_computed() const {
  const std::lock_guard lock(mutex_);
  return rows_computed_;
}

const std::vector<double>& TaskAnchors::row(core::PlatformKind kind, std::size_t from) const {
  PerPlatform& p = platforms_[index_of(kind)];
  if (from >= tasks_.size() || !exit(kind)[from]) {
    throw std::invalid_argument("TaskAnchors::row: task index " + std::to_string(from) +
                                " has no exit anchor on the " + std::string(core::to_string(kind)) +
                                " graph");
  }
  const std::lock_guard lock(mutex_);
  if (!p.rows[from]) {
    if (cache_ == nullptr) {
      p.rows[from] = std::make_unique<const std::vector<double>>(
          row_of(p.graph->distances_from(*exit(kind)[from], entry(kind))));
      ++rows_computed_;
    } else {
      // The cache's row over its slots, read at this ranking's tasks' slots.
      const auto over_slots = cache_->row(kind, p.slot[from], p.cover);
      std::vector<double> out(tasks_.size(), kInf);
      for (std::size_t t = 0; t < tasks_.size(); ++t) {
        if (p.slot[t] != kNoSlot) out[t] = (*over_slots)[p.slot[t]];
      }
      p.rows[from] = std::make_unique<const std::vector<double>>(std::move(out));
      ++rows_computed_;
    }
  }
  return *p.rows[from];
}

namespace {

// The platforms some robot has (index: PlatformKind).
std::array<bool, 2> used(const std::vector<PlanningRobot>& robots) {
  std::array<bool, 2> out{false, false};
  for (const PlanningRobot& r : robots) out[index_of(r.platform)] = true;
  return out;
}

// `graph_for` limited to the platforms some robot has.
GraphFor only_used(const std::vector<PlanningRobot>& robots, const GraphFor& graph_for) {
  return [in = used(robots), graph_for](core::PlatformKind kind) -> const mapping::PathwayGraph* {
    return in[index_of(kind)] && graph_for ? graph_for(kind) : nullptr;
  };
}

}  // namespace

GraphTravelCost::GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                                 const GraphFor& graph_for)
    : GraphTravelCost(robots, std::make_shared<const TaskAnchors>(std::move(tasks),
                                                                  only_used(robots, graph_for))) {}

GraphTravelCost::GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                                 const TaskAnchorCache& cache)
    : GraphTravelCost(robots,
                      std::make_shared<const TaskAnchors>(std::move(tasks), cache, used(robots))) {}

GraphTravelCost::GraphTravelCost(std::vector<PlanningRobot> robots,
                                 std::shared_ptr<const TaskAnchors> anchors)
    : robots_(std::move(robots)), anchors_(std::move(anchors)) {
  if (!anchors_) throw std::invalid_argument("GraphTravelCost: task anchors must not be null");
  for (const PlanningRobot& r : robots_) r.validate();
  const std::size_t n = anchors_->tasks().size();
  for (auto& rows : rows_) rows.resize(n);
  // Per robot: where its home is where it is, one search to every entry and exit; else one to
  // every entry, and its home's row kept by the cache (a home does not move) or, without one, a
  // search from its home to every exit.
  const std::vector<double> none(n, kInf);
  for (const PlanningRobot& r : robots_) {
    const mapping::PathwayGraph* graph = anchors_->graph(r.platform);
    std::optional<mapping::Anchor> at;
    if (graph != nullptr) at = anchor_near(*graph, r.position);
    to_task_m_.push_back(none);
    home_m_.push_back(none);
    if (graph != nullptr && r.home == r.position) {
      if (at) {
        const std::vector<double> both =
            row_of(graph->distances_from(*at, anchors_->ends(r.platform)));
        std::copy(both.begin(), both.begin() + static_cast<std::ptrdiff_t>(n),
                  to_task_m_.back().begin());
        std::copy(both.begin() + static_cast<std::ptrdiff_t>(n), both.end(),
                  home_m_.back().begin());
        ++searches_;
      }
    } else if (graph != nullptr) {
      if (at) {
        to_task_m_.back() = row_of(graph->distances_from(*at, anchors_->entry(r.platform)));
        ++searches_;
      }
      if (auto kept = anchors_->home_row(r.platform, r.home)) {
        home_m_.back() = std::move(*kept);
      } else if (const auto home = anchor_near(*graph, r.home)) {
        home_m_.back() = row_of(graph->distances_from(*home, anchors_->exit(r.platform)));
        ++searches_;
      }
    }
    std::vector<bool> excluded(n, false);
    for (std::size_t t = 0; t < n; ++t) {
      const auto& ex = anchors_->tasks()[t].excluded_robots;
      if (std::find(ex.begin(), ex.end(), r.id) == ex.end()) continue;
      excluded[t] = true;
      to_task_m_.back()[t] = kInf;
    }
    excluded_.push_back(std::move(excluded));
  }
}

void GraphTravelCost::check(std::size_t robot, std::size_t task) const {
  const std::size_t n = anchors_->tasks().size();
  if (robot >= robots_.size() || task >= n) {
    throw std::out_of_range("GraphTravelCost: robot " + std::to_string(robot) + " / task " +
                            std::to_string(task) + " out of range (" +
                            std::to_string(robots_.size()) + " robots, " + std::to_string(n) +
                            " tasks)");
  }
}

std::optional<double> GraphTravelCost::distance_m(std::size_t robot, std::size_t task) const {
  check(robot, task);
  return value(to_task_m_[robot][task]);
}

std::optional<double> GraphTravelCost::home_m(std::size_t robot, std::size_t task) const {
  check(robot, task);
  return value(home_m_[robot][task]);
}

std::optional<double> GraphTravelCost::between_m(std::size_t robot, std::size_t from,
                                                 std::size_t to) const {
  check(robot, from);
  check(robot, to);
  if (excluded_[robot][to]) return std::nullopt;
  const core::PlatformKind k = kind(robot);
  const auto& exit = anchors_->exit(k)[from];
  if (!exit || !anchors_->entry(k)[to]) return std::nullopt;
  const std::vector<double>*& row = rows_[index_of(k)][from];
  if (row == nullptr) row = &anchors_->row(k, from);
  return value((*row)[to]);
}

std::optional<double> GraphTravelCost::robot_to_task(std::size_t robot, std::size_t task) const {
  const auto m = distance_m(robot, task);
  if (!m) return std::nullopt;
  return *m / robots_[robot].speed_mps + anchors_->extra_s(kind(robot))[task];
}

std::optional<double> GraphTravelCost::task_to_task(std::size_t robot, std::size_t from,
                                                    std::size_t to) const {
  const auto m = between_m(robot, from, to);
  if (!m) return std::nullopt;
  return *m / robots_[robot].speed_mps + anchors_->extra_s(kind(robot))[to];
}

std::optional<double> GraphTravelCost::task_to_home(std::size_t robot, std::size_t task) const {
  const auto m = home_m(robot, task);
  if (!m) return std::nullopt;
  return *m / robots_[robot].speed_mps;
}

}  // namespace adit::server
