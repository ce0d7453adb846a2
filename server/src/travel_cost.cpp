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

std::optional<mapping::Anchor> AnchorCache::anchor(const mapping::PathwayGraph& graph,
                                                   const core::Vec3& p) const {
  const Key key{&graph, p.x(), p.y(), p.z()};
  {
    const std::lock_guard lock(mutex_);
    const auto it = anchors_.find(key);
    if (it != anchors_.end()) return it->second;
  }
  auto a = anchor_near(graph, p);
  const std::lock_guard lock(mutex_);
  return anchors_.emplace(key, std::move(a)).first->second;
}

std::size_t AnchorCache::size() const {
  const std::lock_guard lock(mutex_);
  return anchors_.size();
}

TaskAnchors::TaskAnchors(std::vector<PlanningTask> tasks, const GraphFor& graph_for,
                         const AnchorCache* cache)
    : tasks_(std::move(tasks)) {
  const auto anchor = [cache](const mapping::PathwayGraph& g, const core::Vec3& p) {
    return cache != nullptr ? cache->anchor(g, p) : anchor_near(g, p);
  };
  for (const PlanningTask& t : tasks_) t.validate();
  for (const core::PlatformKind kind : kPlatforms) {
    PerPlatform& p = platforms_[index_of(kind)];
    p.entry.resize(tasks_.size());
    p.exit.resize(tasks_.size());
    p.extra_s.assign(tasks_.size(), 0.0);
    p.rows.resize(tasks_.size());
    p.graph = graph_for ? graph_for(kind) : nullptr;
    if (p.graph == nullptr) continue;
    for (std::size_t t = 0; t < tasks_.size(); ++t) {
      const TaskGeometry* g = tasks_[t].for_platform(kind);
      if (g == nullptr) continue;
      p.extra_s[t] = std::max(0.0, g->duration_s - tasks_[t].base_duration_s());
      p.entry[t] = anchor(*p.graph, g->entry);
      p.exit[t] = g->exit == g->entry ? p.entry[t] : anchor(*p.graph, g->exit);
    }
  }
}

const mapping::PathwayGraph* TaskAnchors::graph(core::PlatformKind kind) const {
  return platforms_[index_of(kind)].graph;
}

const std::vector<std::optional<mapping::Anchor>>& TaskAnchors::entry(
    core::PlatformKind kind) const {
  return platforms_[index_of(kind)].entry;
}

const std::vector<std::optional<mapping::Anchor>>& TaskAnchors::exit(
    core::PlatformKind kind) const {
  return platforms_[index_of(kind)].exit;
}

const std::vector<double>& TaskAnchors::extra_s(core::PlatformKind kind) const {
  return platforms_[index_of(kind)].extra_s;
}

const std::vector<double>& TaskAnchors::row(core::PlatformKind kind, std::size_t from) const {
  PerPlatform& p = platforms_[index_of(kind)];
  if (from >= tasks_.size() || !p.exit[from]) {
    throw std::invalid_argument("TaskAnchors::row: task index " + std::to_string(from) +
                                " has no exit anchor on the " + std::string(core::to_string(kind)) +
                                " graph");
  }
  const std::lock_guard lock(mutex_);
  if (!p.rows[from]) {
    p.rows[from] = std::make_unique<const std::vector<double>>(
        row_of(p.graph->distances_from(*p.exit[from], p.entry)));
    ++rows_computed_;
  }
  return *p.rows[from];
}

std::size_t TaskAnchors::rows_computed() const {
  const std::lock_guard lock(mutex_);
  return rows_computed_;
}

namespace {

// `graph_for` limited to the platforms some robot has.
GraphFor only_used(const std::vector<PlanningRobot>& robots, const GraphFor& graph_for) {
  std::array<bool, 2> used{false, false};
  for (const PlanningRobot& r : robots) used[index_of(r.platform)] = true;
  return [used, graph_for](core::PlatformKind kind) -> const mapping::PathwayGraph* {
    return used[index_of(kind)] && graph_for ? graph_for(kind) : nullptr;
  };
}

}  // namespace

GraphTravelCost::GraphTravelCost(std::vector<PlanningRobot> robots, std::vector<PlanningTask> tasks,
                                 const GraphFor& graph_for, const AnchorCache* cache)
    : GraphTravelCost(robots, std::make_shared<const TaskAnchors>(
                                  std::move(tasks), only_used(robots, graph_for), cache)) {}

GraphTravelCost::GraphTravelCost(std::vector<PlanningRobot> robots,
                                 std::shared_ptr<const TaskAnchors> anchors)
    : robots_(std::move(robots)), anchors_(std::move(anchors)) {
  if (!anchors_) throw std::invalid_argument("GraphTravelCost: task anchors must not be null");
  for (const PlanningRobot& r : robots_) r.validate();
  const std::size_t n = anchors_->tasks().size();
  for (auto& rows : rows_) rows.resize(n);
  // One search per robot to every entry, one from its home to every exit.
  const std::vector<double> none(n, kInf);
  for (const PlanningRobot& r : robots_) {
    const mapping::PathwayGraph* graph = anchors_->graph(r.platform);
    std::optional<mapping::Anchor> at;
    std::optional<mapping::Anchor> home;
    if (graph != nullptr) {
      at = anchor_near(*graph, r.position);
      home = r.home == r.position ? at : anchor_near(*graph, r.home);
    }
    if (at) {
      to_task_m_.push_back(row_of(graph->distances_from(*at, anchors_->entry(r.platform))));
      ++searches_;
    } else {
      to_task_m_.push_back(none);
    }
    if (home) {
      home_m_.push_back(row_of(graph->distances_from(*home, anchors_->exit(r.platform))));
      ++searches_;
    } else {
      home_m_.push_back(none);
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
