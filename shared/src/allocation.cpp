#include "adit/core/allocation.hpp"

#include "adit/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>

namespace adit::core {
namespace internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
// Moves must lower the makespan by more than this share of it.
constexpr double kRelativeEpsilon = 1e-12;

void require_travel(double v, const char* what, std::size_t a, std::size_t b, std::size_t c) {
  if (!std::isfinite(v) || v < 0.0) {
    std::string where = std::string(what) + "(" + std::to_string(a) + ", " + std::to_string(b);
    if (c != kNone) where += ", " + std::to_string(c);
    throw std::invalid_argument("travel cost " + where +
                                ") must be finite and >= 0 (nullopt for unreachable), got " +
                                std::to_string(v));
  }
}

void validate(const std::vector<AllocationRobot>& robots, const std::vector<AllocationTask>& tasks,
              const AllocationOptions& options) {
  std::unordered_set<std::string> robot_ids;
  for (std::size_t r = 0; r < robots.size(); ++r) {
    if (robots[r].id.empty()) {
      throw std::invalid_argument("allocation robot id at index " + std::to_string(r) +
                                  " must not be empty");
    }
    if (!robot_ids.insert(robots[r].id).second) {
      throw std::invalid_argument("allocation robot id '" + robots[r].id +
                                  "' appears twice; ids must be unique");
    }
  }
  std::unordered_set<std::int64_t> task_ids;
  for (const auto& t : tasks) {
    const std::string name = "allocation task " + std::to_string(t.id);
    if (!task_ids.insert(t.id).second) {
      throw std::invalid_argument(name + " appears twice; task ids must be unique");
    }
    require_finite(t.priority, name + " priority");
    require_finite(t.duration, name + " duration");
    if (t.duration < 0.0) {
      throw std::invalid_argument(name + " duration must be >= 0, got " +
                                  std::to_string(t.duration));
    }
  }
  if (!options.ranking) {
    throw std::invalid_argument("allocation options ranking must not be empty");
  }
}

[[nodiscard]] bool platform_fits(const AllocationRobot& r, const AllocationTask& t) {
  return !t.platform || *t.platform == r.platform;
}

[[nodiscard]] bool capabilities_fit(const AllocationRobot& r, const AllocationTask& t) {
  return (r.capabilities & t.required_capabilities) == t.required_capabilities;
}

// Task-to-task legs read straight from a precomputed matrix (+inf: unreachable).
struct MatrixLegs {
  const Eigen::MatrixXd& between;
  [[nodiscard]] double operator()(std::size_t /*robot*/, std::size_t from, std::size_t to) const {
    return between(static_cast<Eigen::Index>(from), static_cast<Eigen::Index>(to));
  }
};

// Task-to-task legs asked from the caller's TravelCost, validated.
struct CallbackLegs {
  const TravelCost& costs;
  [[nodiscard]] double operator()(std::size_t robot, std::size_t from, std::size_t to) const {
    const auto v = costs.task_to_task(robot, from, to);
    if (!v) return kInf;
    require_travel(*v, "task_to_task", robot, from, to);
    return *v;
  }
};

// The allocation search: a ranked sequential construction, then makespan-lowering moves.
// Routes hold task indices; `entry_` the robot-to-task costs (+inf: incapable or unreachable).
template <typename Legs>
class Allocator {
 public:
  Allocator(const std::vector<AllocationRobot>& robots, const std::vector<AllocationTask>& tasks,
            std::vector<double> entry, Legs legs, const AllocationOptions& options)
      : robots_(robots),
        tasks_(tasks),
        n_robots_(robots.size()),
        n_tasks_(tasks.size()),
        entry_(std::move(entry)),
        legs_(legs),
        options_(options),
        routes_(n_robots_),
        finish_(n_robots_, 0.0),
        assigned_(n_tasks_, false) {}

  void construct() {
    std::vector<Candidate> best(n_robots_);
    for (std::size_t r = 0; r < n_robots_; ++r) best[r] = best_next(r);
    while (true) {
      std::size_t winner = kNone;
      for (std::size_t r = 0; r < n_robots_; ++r) {
        if (best[r].task != kNone && (winner == kNone || ranks_before(best[r], best[winner]))) {
          winner = r;
        }
      }
      if (winner == kNone) break;
      const std::size_t t = best[winner].task;
      routes_[winner].push_back(t);
      finish_[winner] += best[winner].travel + tasks_[t].duration;
      assigned_[t] = true;
      for (std::size_t r = 0; r < n_robots_; ++r) {
        if (r == winner || best[r].task == t) best[r] = best_next(r);
      }
    }
    insert_leftovers();
  }

  void improve() {
    if (n_robots_ == 0) return;
    for (std::size_t move = 0; move < options_.max_improvement_moves; ++move) {
      if (!improve_critical()) break;
    }
  }

  [[nodiscard]] Allocation result() const {
    Allocation out;
    for (std::size_t r = 0; r < n_robots_; ++r) {
      RobotRoute route;
      route.robot_id = robots_[r].id;
      for (const std::size_t t : routes_[r]) route.task_ids.push_back(tasks_[t].id);
      route.finish = finish_[r];
      out.makespan = std::max(out.makespan, route.finish);
      out.total_cost += route.finish;
      out.routes.push_back(std::move(route));
    }
    return out;
  }

  [[nodiscard]] bool assigned(std::size_t t) const { return assigned_[t]; }

 private:
  struct Candidate {
    std::size_t task{kNone};
    std::size_t robot{kNone};
    double key{kInf};
    double travel{kInf};
  };

  [[nodiscard]] double entry(std::size_t r, std::size_t t) const {
    return entry_[r * n_tasks_ + t];
  }
  // Cost for robot r from `from` (kNone: its start) to the entry of task t.
  [[nodiscard]] double step(std::size_t r, std::size_t from, std::size_t t) const {
    return from == kNone ? entry(r, t) : legs_(r, from, t);
  }
  [[nodiscard]] double route_cost(std::size_t r, const std::vector<std::size_t>& route) const {
    double total = 0.0;
    std::size_t at = kNone;
    for (const std::size_t t : route) {
      total += step(r, at, t) + tasks_[t].duration;
      at = t;
    }
    return total;
  }
  [[nodiscard]] double eps() const {
    const double makespan = *std::max_element(finish_.begin(), finish_.end());
    return kRelativeEpsilon * std::max(1.0, makespan);
  }

  // Smaller key first; then higher priority, lower task index, lower robot index.
  [[nodiscard]] bool ranks_before(const Candidate& a, const Candidate& b) const {
    if (a.key != b.key) return a.key < b.key;
    const double pa = tasks_[a.task].priority;
    const double pb = tasks_[b.task].priority;
    if (pa != pb) return pa > pb;
    if (a.task != b.task) return a.task < b.task;
    return a.robot < b.robot;
  }

  // The best-ranked unassigned task robot r can take next from the end of its route.
  [[nodiscard]] Candidate best_next(std::size_t r) const {
    Candidate best;
    const std::size_t from = routes_[r].empty() ? kNone : routes_[r].back();
    for (std::size_t t = 0; t < n_tasks_; ++t) {
      if (assigned_[t] || entry(r, t) == kInf) continue;
      const double travel = step(r, from, t);
      if (travel == kInf) continue;
      const double key = options_.ranking({travel, finish_[r] + travel, tasks_[t].priority});
      if (std::isnan(key)) {
        throw std::invalid_argument("allocation ranking metric must not return NaN");
      }
      const Candidate c{t, r, key, travel};
      if (best.task == kNone || ranks_before(c, best)) best = c;
    }
    return best;
  }

  // Added cost of putting task t at position `at` of robot r's route.
  [[nodiscard]] double insertion_cost(std::size_t r, const std::vector<std::size_t>& route,
                                      std::size_t at, std::size_t t) const {
    const std::size_t prev = at == 0 ? kNone : route[at - 1];
    double added = step(r, prev, t) + tasks_[t].duration;
    if (at < route.size()) added += legs_(r, t, route[at]) - step(r, prev, route[at]);
    return added;
  }

  // Cheapest position for task t in robot r's route: (added cost, position).
  [[nodiscard]] std::pair<double, std::size_t> best_insertion(std::size_t r,
                                                              const std::vector<std::size_t>& route,
                                                              std::size_t t) const {
    std::pair<double, std::size_t> best{kInf, 0};
    if (entry(r, t) == kInf) return best;
    for (std::size_t at = 0; at <= route.size(); ++at) {
      const double added = insertion_cost(r, route, at, t);
      if (added < best.first) best = {added, at};
    }
    return best;
  }

  // Saved cost of taking position `at` out of robot r's route (-inf when the remaining legs
  // cannot be travelled).
  [[nodiscard]] double removal_saving(std::size_t r, std::size_t at) const {
    const auto& route = routes_[r];
    const std::size_t prev = at == 0 ? kNone : route[at - 1];
    double saved = step(r, prev, route[at]) + tasks_[route[at]].duration;
    if (at + 1 < route.size()) {
      saved += legs_(r, route[at], route[at + 1]) - step(r, prev, route[at + 1]);
    }
    return saved;
  }

  // Cost of the legs into and out of position `at` of robot r's route, and of the task there,
  // if that position held task t (+inf when r cannot do t).
  [[nodiscard]] double cost_at(std::size_t r, std::size_t at, std::size_t t) const {
    const auto& route = routes_[r];
    if (entry(r, t) == kInf) return kInf;
    const std::size_t prev = at == 0 ? kNone : route[at - 1];
    double cost = step(r, prev, t) + tasks_[t].duration;
    if (at + 1 < route.size()) cost += legs_(r, t, route[at + 1]);
    return cost;
  }

  // Tasks that no robot could take next from its route end: cheapest insertion anywhere.
  void insert_leftovers() {
    for (std::size_t t = 0; t < n_tasks_; ++t) {
      if (assigned_[t]) continue;
      std::size_t robot = kNone;
      double best_finish = kInf;
      std::size_t best_at = 0;
      for (std::size_t r = 0; r < n_robots_; ++r) {
        const auto [added, at] = best_insertion(r, routes_[r], t);
        if (finish_[r] + added < best_finish) {
          best_finish = finish_[r] + added;
          robot = r;
          best_at = at;
        }
      }
      if (robot == kNone) continue;
      routes_[robot].insert(routes_[robot].begin() + static_cast<std::ptrdiff_t>(best_at), t);
      finish_[robot] = route_cost(robot, routes_[robot]);
      assigned_[t] = true;
    }
  }

  // A candidate move involving the critical robot and at most one other robot.
  struct Move {
    enum class Kind { kRelocate, kSwap, kReorder } kind{Kind::kRelocate};
    std::size_t other{kNone};  // the other robot (kReorder: the critical one)
    std::size_t from{0};       // position in the critical route
    std::size_t to{0};         // position in the other route
    double worst{kInf};        // max of the two new route costs
    double sum{kInf};          // their sum
  };

  void consider(Move& best, Move candidate) const {
    if (candidate.worst < best.worst ||
        (candidate.worst == best.worst && candidate.sum < best.sum)) {
      best = candidate;
    }
  }

  // Finds the best move that lowers the critical robot's finish without raising the other
  // robot's above it, and applies it. Returns false when there is none.
  bool improve_critical() {
    std::size_t crit = 0;
    for (std::size_t r = 1; r < n_robots_; ++r) {
      if (finish_[r] > finish_[crit]) crit = r;
    }
    const auto& route = routes_[crit];
    if (route.empty()) return false;
    const double limit = finish_[crit] - eps();
    Move best;
    std::vector<std::size_t> reduced;
    for (std::size_t i = 0; i < route.size(); ++i) {
      const std::size_t t = route[i];
      const double saving = removal_saving(crit, i);
      const double crit_after = finish_[crit] - saving;
      // Relocate to another robot. With costs that obey the triangle inequality (shortest
      // paths do) an insertion adds at least the task's duration, which prunes most robots.
      for (std::size_t q = 0; q < n_robots_ && crit_after < limit; ++q) {
        if (q == crit || finish_[q] + tasks_[t].duration >= std::min(limit, best.worst)) continue;
        const auto [added, at] = best_insertion(q, routes_[q], t);
        const double q_after = finish_[q] + added;
        consider(best, {Move::Kind::kRelocate, q, i, at, std::max(crit_after, q_after),
                        crit_after + q_after});
      }
      // Swap with a task of another robot. Under the triangle inequality the incoming task's
      // duration must be below what taking t out saves.
      const double crit_here = cost_at(crit, i, t);
      const double max_duration = std::isfinite(saving) ? saving : kInf;
      for (std::size_t q = 0; q < n_robots_; ++q) {
        if (q == crit || entry(q, t) == kInf) continue;
        for (std::size_t k = 0; k < routes_[q].size(); ++k) {
          const std::size_t u = routes_[q][k];
          if (tasks_[u].duration >= max_duration) continue;
          const double c_after = finish_[crit] + cost_at(crit, i, u) - crit_here;
          if (c_after >= limit) continue;
          const double q_after = finish_[q] + cost_at(q, k, t) - cost_at(q, k, u);
          consider(best,
                   {Move::Kind::kSwap, q, i, k, std::max(c_after, q_after), c_after + q_after});
        }
      }
      // Move within the critical route.
      if (crit_after < limit) {
        reduced = route;
        reduced.erase(reduced.begin() + static_cast<std::ptrdiff_t>(i));
        for (std::size_t at = 0; at <= reduced.size(); ++at) {
          if (at == i) continue;
          const double after = crit_after + insertion_cost(crit, reduced, at, t);
          consider(best, {Move::Kind::kReorder, crit, i, at, after, after});
        }
      }
    }
    if (best.worst >= limit) return false;
    apply(crit, best);
    return true;
  }

  void apply(std::size_t crit, const Move& m) {
    auto& route = routes_[crit];
    const std::size_t t = route[m.from];
    switch (m.kind) {
      case Move::Kind::kRelocate:
        route.erase(route.begin() + static_cast<std::ptrdiff_t>(m.from));
        routes_[m.other].insert(routes_[m.other].begin() + static_cast<std::ptrdiff_t>(m.to), t);
        break;
      case Move::Kind::kSwap: std::swap(route[m.from], routes_[m.other][m.to]); break;
      case Move::Kind::kReorder:
        route.erase(route.begin() + static_cast<std::ptrdiff_t>(m.from));
        route.insert(route.begin() + static_cast<std::ptrdiff_t>(m.to), t);
        break;
    }
    finish_[crit] = route_cost(crit, route);
    finish_[m.other] = route_cost(m.other, routes_[m.other]);
  }

  const std::vector<AllocationRobot>& robots_;
  const std::vector<AllocationTask>& tasks_;
  std::size_t n_robots_;
  std::size_t n_tasks_;
  std::vector<double> entry_;
  Legs legs_;
  const AllocationOptions& options_;
  std::vector<std::vector<std::size_t>> routes_;
  std::vector<double> finish_;
  std::vector<bool> assigned_;
};

template <typename Legs>
Allocation run(const std::vector<AllocationRobot>& robots, const std::vector<AllocationTask>& tasks,
               const TravelCost& costs, Legs legs, const AllocationOptions& options) {
  const std::size_t n_tasks = tasks.size();
  std::vector<double> entry(robots.size() * n_tasks, kInf);
  for (std::size_t r = 0; r < robots.size(); ++r) {
    for (std::size_t t = 0; t < n_tasks; ++t) {
      if (!platform_fits(robots[r], tasks[t]) || !capabilities_fit(robots[r], tasks[t])) continue;
      const auto v = costs.robot_to_task(r, t);
      if (!v) continue;
      require_travel(*v, "robot_to_task", r, t, kNone);
      entry[r * n_tasks + t] = *v;
    }
  }
  Allocator<Legs> allocator(robots, tasks, entry, legs, options);
  allocator.construct();
  allocator.improve();
  Allocation out = allocator.result();
  for (std::size_t t = 0; t < n_tasks; ++t) {
    if (allocator.assigned(t)) continue;
    UnassignedReason reason = UnassignedReason::kUnreachable;
    const auto fits = [&](auto&& pred) { return std::any_of(robots.begin(), robots.end(), pred); };
    if (!fits([&](const AllocationRobot& r) { return platform_fits(r, tasks[t]); })) {
      reason = UnassignedReason::kNoMatchingPlatform;
    } else if (!fits([&](const AllocationRobot& r) {
                 return platform_fits(r, tasks[t]) && capabilities_fit(r, tasks[t]);
               })) {
      reason = UnassignedReason::kMissingCapability;
    }
    out.unassigned.push_back({tasks[t].id, reason});
  }
  return out;
}

void require_matrix(const Eigen::MatrixXd& m, const char* name) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      const double v = m(i, j);
      if (std::isnan(v) || v < 0.0) {
        throw std::invalid_argument(std::string("travel cost matrix ") + name + "(" +
                                    std::to_string(i) + ", " + std::to_string(j) +
                                    ") must be >= 0 (+infinity for unreachable), got " +
                                    std::to_string(v));
      }
    }
  }
}

}  // namespace
}  // namespace internal

MatrixTravelCost::MatrixTravelCost(Eigen::MatrixXd robot_to_task, Eigen::MatrixXd task_to_task)
    : entry_(std::move(robot_to_task)), between_(std::move(task_to_task)) {
  if (between_.rows() != between_.cols() || between_.rows() != entry_.cols()) {
    throw std::invalid_argument(
        "travel cost matrix task_to_task must be square with one row per column of "
        "robot_to_task (tasks), got " +
        std::to_string(between_.rows()) + " x " + std::to_string(between_.cols()) + " for " +
        std::to_string(entry_.cols()) + " tasks");
  }
  internal::require_matrix(entry_, "robot_to_task");
  internal::require_matrix(between_, "task_to_task");
}

std::optional<double> MatrixTravelCost::robot_to_task(std::size_t robot, std::size_t task) const {
  const double v = entry_(static_cast<Eigen::Index>(robot), static_cast<Eigen::Index>(task));
  if (std::isinf(v)) return std::nullopt;
  return v;
}

std::optional<double> MatrixTravelCost::task_to_task(std::size_t /*robot*/, std::size_t from,
                                                     std::size_t to) const {
  const double v = between_(static_cast<Eigen::Index>(from), static_cast<Eigen::Index>(to));
  if (std::isinf(v)) return std::nullopt;
  return v;
}

RankingMetric arrival_ranking() {
  return [](const RankCandidate& c) { return c.arrival; };
}

RankingMetric priority_weighted_ranking(double weight) {
  require_finite(weight, "priority ranking weight");
  if (weight < 0.0) {
    throw std::invalid_argument("priority ranking weight must be >= 0, got " +
                                std::to_string(weight));
  }
  return [weight](const RankCandidate& c) { return c.arrival - weight * c.priority; };
}

std::string_view to_string(UnassignedReason reason) {
  switch (reason) {
    case UnassignedReason::kNoMatchingPlatform: return "no_matching_platform";
    case UnassignedReason::kMissingCapability: return "missing_capability";
    case UnassignedReason::kUnreachable: return "unreachable";
  }
  return "unknown";
}

Allocation allocate(const std::vector<AllocationRobot>& robots,
                    const std::vector<AllocationTask>& tasks, const TravelCost& costs,
                    const AllocationOptions& options) {
  internal::validate(robots, tasks, options);
  if (const auto* matrix = dynamic_cast<const MatrixTravelCost*>(&costs)) {
    if (static_cast<std::size_t>(matrix->entry().rows()) != robots.size() ||
        static_cast<std::size_t>(matrix->entry().cols()) != tasks.size()) {
      throw std::invalid_argument(
          "travel cost matrix robot_to_task must be robots x tasks (" +
          std::to_string(robots.size()) + " x " + std::to_string(tasks.size()) + "), got " +
          std::to_string(matrix->entry().rows()) + " x " + std::to_string(matrix->entry().cols()));
    }
    return internal::run(robots, tasks, costs, internal::MatrixLegs{matrix->between()}, options);
  }
  return internal::run(robots, tasks, costs, internal::CallbackLegs{costs}, options);
}

}  // namespace adit::core
