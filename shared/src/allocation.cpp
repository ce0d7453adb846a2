#include "adit/core/allocation.hpp"

#include "adit/core/geometry.hpp"

#include "allocation_exact.hpp"
#include "split_mix.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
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
  require_finite(options.priority_weight, "allocation options priority_weight");
  if (options.priority_weight < 0.0) {
    throw std::invalid_argument("allocation options priority_weight must be >= 0, got " +
                                std::to_string(options.priority_weight));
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

// A route's cost (travel + durations, the way home included for closed routes) and value (the
// cost plus the weighted arrival times, what the objectives add up).
struct RouteCost {
  double finish{0.0};
  double value{0.0};
};

// The problem as the searches see it: dense entry (and home) costs, legs on demand.
template <typename Legs>
struct Problem {
  const std::vector<AllocationTask>& tasks;
  std::size_t n_robots;
  std::size_t n_tasks;
  std::vector<double> entry;   // robots x tasks; +inf: the robot cannot do or reach the task
  std::vector<double> home;    // robots x tasks; empty for open routes
  std::vector<double> weight;  // per task: priority_weight x max(priority, 0)
  Legs legs;
  AllocationObjective objective;

  [[nodiscard]] double entry_cost(std::size_t r, std::size_t t) const {
    return entry[r * n_tasks + t];
  }
  // Cost for robot r from `from` (kNone: its start) to `to` (kNone: the route's end).
  [[nodiscard]] [[gnu::always_inline]] double link(std::size_t r, std::size_t from,
                                                   std::size_t to) const {
    if (to == kNone) return from == kNone || home.empty() ? 0.0 : home[r * n_tasks + from];
    return from == kNone ? entry_cost(r, to) : legs(r, from, to);
  }
  [[nodiscard]] RouteCost evaluate(std::size_t r, const std::vector<std::size_t>& route) const {
    double time = 0.0;
    double weighted = 0.0;
    std::size_t at = kNone;
    for (const std::size_t t : route) {
      time += link(r, at, t);
      weighted += weight[t] * time;
      time += tasks[t].duration;
      at = t;
    }
    time += link(r, at, kNone);
    return {time, time + weighted};
  }
  // The objective of a set of route values: its primary value (what is minimised) and the sum.
  [[nodiscard]] double primary(const std::vector<double>& values) const {
    if (objective == AllocationObjective::kTotal) {
      return std::accumulate(values.begin(), values.end(), 0.0);
    }
    return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
  }
};

// The ranked construction, then makespan-lowering relocate / swap moves with the critical
// robot. Routes hold task indices.
template <typename Legs>
class Allocator {
 public:
  Allocator(const Problem<Legs>& problem, const AllocationOptions& options)
      : p_(problem),
        options_(options),
        n_robots_(problem.n_robots),
        n_tasks_(problem.n_tasks),
        routes_(n_robots_),
        finish_(n_robots_, 0.0),
        assigned_(n_tasks_, false) {}

  void construct() {
    std::vector<double> busy(n_robots_, 0.0);  // when each robot is done with its last task
    std::vector<Candidate> best(n_robots_);
    for (std::size_t r = 0; r < n_robots_; ++r) best[r] = best_next(r, busy[r]);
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
      busy[winner] += best[winner].travel + p_.tasks[t].duration;
      assigned_[t] = true;
      for (std::size_t r = 0; r < n_robots_; ++r) {
        if (r == winner || best[r].task == t) best[r] = best_next(r, busy[r]);
      }
    }
    for (std::size_t r = 0; r < n_robots_; ++r) finish_[r] = p_.evaluate(r, routes_[r]).finish;
    insert_leftovers();
  }

  void improve() {
    if (n_robots_ == 0) return;
    for (std::size_t move = 0; move < options_.max_improvement_moves; ++move) {
      if (!improve_critical()) break;
    }
  }

  [[nodiscard]] const std::vector<std::vector<std::size_t>>& routes() const { return routes_; }

  // Takes these routes (of the tasks allocated) in place of its own.
  void adopt(std::vector<std::vector<std::size_t>> routes) {
    routes_ = std::move(routes);
    for (std::size_t r = 0; r < n_robots_; ++r) finish_[r] = p_.evaluate(r, routes_[r]).finish;
  }

 private:
  struct Candidate {
    std::size_t task{kNone};
    std::size_t robot{kNone};
    double key{kInf};
    double travel{kInf};
  };

  [[nodiscard]] double entry(std::size_t r, std::size_t t) const { return p_.entry_cost(r, t); }
  [[nodiscard]] double link(std::size_t r, std::size_t from, std::size_t to) const {
    return p_.link(r, from, to);
  }
  [[nodiscard]] double duration(std::size_t t) const { return p_.tasks[t].duration; }
  [[nodiscard]] double eps() const {
    const double makespan = *std::max_element(finish_.begin(), finish_.end());
    return kRelativeEpsilon * std::max(1.0, makespan);
  }

  // Smaller key first; then higher priority, lower task index, lower robot index.
  [[nodiscard]] bool ranks_before(const Candidate& a, const Candidate& b) const {
    if (a.key != b.key) return a.key < b.key;
    const double pa = p_.tasks[a.task].priority;
    const double pb = p_.tasks[b.task].priority;
    if (pa != pb) return pa > pb;
    if (a.task != b.task) return a.task < b.task;
    return a.robot < b.robot;
  }

  // The best-ranked unassigned task robot r (busy until `busy`) can take next from its route end.
  [[nodiscard]] Candidate best_next(std::size_t r, double busy) const {
    Candidate best;
    const std::size_t from = routes_[r].empty() ? kNone : routes_[r].back();
    for (std::size_t t = 0; t < n_tasks_; ++t) {
      if (assigned_[t] || entry(r, t) == kInf) continue;
      const double travel = link(r, from, t);
      if (travel == kInf) continue;
      const double key = options_.ranking({travel, busy + travel, p_.tasks[t].priority});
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
    const std::size_t next = at < route.size() ? route[at] : kNone;
    return link(r, prev, t) + duration(t) + link(r, t, next) - link(r, prev, next);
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
    const std::size_t next = at + 1 < route.size() ? route[at + 1] : kNone;
    return link(r, prev, route[at]) + duration(route[at]) + link(r, route[at], next) -
           link(r, prev, next);
  }

  // Cost of the legs into and out of position `at` of robot r's route, and of the task there,
  // if that position held task t (+inf when r cannot do t).
  [[nodiscard]] double cost_at(std::size_t r, std::size_t at, std::size_t t) const {
    const auto& route = routes_[r];
    if (entry(r, t) == kInf) return kInf;
    const std::size_t prev = at == 0 ? kNone : route[at - 1];
    const std::size_t next = at + 1 < route.size() ? route[at + 1] : kNone;
    return link(r, prev, t) + duration(t) + link(r, t, next);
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
      finish_[robot] = p_.evaluate(robot, routes_[robot]).finish;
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
        if (q == crit || finish_[q] + duration(t) >= std::min(limit, best.worst)) continue;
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
          if (duration(u) >= max_duration) continue;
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
    finish_[crit] = p_.evaluate(crit, route).finish;
    finish_[m.other] = p_.evaluate(m.other, routes_[m.other]).finish;
  }

  const Problem<Legs>& p_;
  const AllocationOptions& options_;
  std::size_t n_robots_;
  std::size_t n_tasks_;
  std::vector<std::vector<std::size_t>> routes_;
  std::vector<double> finish_;
  std::vector<bool> assigned_;
};

// Ruin and recreate with slack-induced string removals (SISR, Christiaens and Vanden Berghe
// 2020) under simulated annealing: each iteration removes a few strings of consecutive tasks
// from routes near a random task, reinserts the removed tasks one by one at their best
// position (skipping each position with a small chance), and keeps the result by the
// annealing rule. The best allocation seen is returned.
template <typename Legs>
class Search {
 public:
  Search(const Problem<Legs>& problem, const AllocationOptions& options,
         const std::vector<std::vector<std::size_t>>& start)
      : p_(problem), options_(options), rng_(options.seed) {
    current_.routes.resize(p_.n_robots);
    current_.route_of.assign(p_.n_tasks, kNone);
    current_.position.assign(p_.n_tasks, 0);
    for (std::size_t r = 0; r < p_.n_robots; ++r) {
      current_.routes[r].tasks = start[r];
      for (const std::size_t t : start[r]) {
        current_.route_of[t] = r;
        pool_.push_back(t);
      }
      refresh(current_.routes[r], r, current_.position);
    }
    balance_ = p_.objective == AllocationObjective::kMakespan
                   ? kSumWeight / static_cast<double>(std::max<std::size_t>(p_.n_robots, 1))
                   : 1.0;
  }

  [[nodiscard]] std::vector<std::vector<std::size_t>> run() {
    std::vector<std::vector<std::size_t>> best_routes = routes_of(current_);
    if (pool_.size() < 2 || p_.n_robots == 0) return best_routes;
    build_neighbours();
    full_scan_ = pool_.size() + p_.n_robots <= kFullScanPositions;
    double current_score = score(current_);
    Value best = value(current_);
    double sum = 0.0;
    for (const auto& route : current_.routes) sum += route.value;
    const double scale = sum / static_cast<double>(pool_.size());
    if (!(scale > 0.0)) return best_routes;  // nothing costs anything: any allocation is optimal
    const double t0 = kStartTemperature * scale;
    const double t1 = kEndTemperature * scale;
    const std::size_t iterations = options_.search_iterations;
    backup_.resize(p_.n_robots);
    touched_.assign(p_.n_robots, false);
    for (std::size_t it = 0; it < iterations; ++it) {
      const double temperature =
          t0 * std::pow(t1 / t0, static_cast<double>(it) / static_cast<double>(iterations));
      ruin(current_);
      const bool complete = recreate(current_);
      const double s = complete ? score(current_) : kInf;
      if (!(s < current_score - temperature * std::log(1.0 - rng_.unit()))) {
        restore(current_);
        continue;
      }
      for (const std::size_t r : saved_) touched_[r] = false;
      saved_.clear();
      {
        current_score = s;
        const Value v = value(current_);
        if (v.primary < best.primary - kRelativeEpsilon * std::max(1.0, best.primary) ||
            (v.primary <= best.primary && v.sum < best.sum)) {
          best = v;
          best_routes = routes_of(current_);
        }
      }
    }
    return best_routes;
  }

 private:
  // Average number of tasks removed per iteration, longest string, chance to skip a position.
  static constexpr double kMeanRemoved = 10.0;
  static constexpr std::size_t kMaxString = 10;
  static constexpr double kBlinkRate = 0.01;
  // Makespan: the annealing minimises max + (kSumWeight / robots) x sum of route values, the
  // sum steering idle capacity where it is cheapest.
  static constexpr double kSumWeight = 0.1;
  // Annealing temperatures, as shares of the mean route value per task.
  static constexpr double kStartTemperature = 0.2;
  static constexpr double kEndTemperature = 0.002;
  static constexpr std::size_t kNeighbours = 64;
  // Up to this many positions in all, every one is tried for a reinsertion; above, only those
  // next to the kInsertNeighbours nearest tasks and at either end of each route.
  static constexpr std::size_t kFullScanPositions = 300;
  static constexpr std::size_t kInsertNeighbours = 24;

  struct Route {
    std::vector<std::size_t> tasks;
    std::vector<double> depart;  // per position: when the robot leaves that task
    std::vector<double> later;   // per position + 1: sum of weights from there on
    double finish{0.0};
    double value{0.0};
  };
  struct State {
    std::vector<Route> routes;
    std::vector<std::size_t> route_of;  // per task: its robot, kNone when removed or unassigned
    std::vector<std::size_t> position;  // per task in a route: its position there
  };
  struct Value {
    double primary{kInf};
    double sum{kInf};
  };

  // Keeps a copy of route r before its first change in this iteration.
  void touch(const State& s, std::size_t r) {
    if (touched_[r]) return;
    touched_[r] = true;
    backup_[r] = s.routes[r];
    saved_.push_back(r);
  }
  // Puts back every route changed in this iteration.
  void restore(State& s) {
    for (const std::size_t r : saved_) {
      std::swap(s.routes[r], backup_[r]);
      const auto& tasks = s.routes[r].tasks;
      for (std::size_t k = 0; k < tasks.size(); ++k) {
        s.route_of[tasks[k]] = r;
        s.position[tasks[k]] = k;
      }
      touched_[r] = false;
    }
    saved_.clear();
  }

  void refresh(Route& route, std::size_t r, std::vector<std::size_t>& position) const {
    const std::size_t n = route.tasks.size();
    route.depart.resize(n);
    route.later.assign(n + 1, 0.0);
    double time = 0.0;
    double weighted = 0.0;
    std::size_t at = kNone;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t t = route.tasks[k];
      time += p_.link(r, at, t);
      weighted += p_.weight[t] * time;
      time += p_.tasks[t].duration;
      route.depart[k] = time;
      position[t] = k;
      at = t;
    }
    for (std::size_t k = n; k-- > 0;)
      route.later[k] = route.later[k + 1] + p_.weight[route.tasks[k]];
    route.finish = time + p_.link(r, at, kNone);
    route.value = route.finish + weighted;
  }

  [[nodiscard]] Value value(const State& s) const {
    double max = 0.0;
    double sum = 0.0;
    for (const auto& route : s.routes) {
      max = std::max(max, route.value);
      sum += route.value;
    }
    return {p_.objective == AllocationObjective::kTotal ? sum : max, sum};
  }
  [[nodiscard]] double score(const State& s) const {
    const Value v = value(s);
    return p_.objective == AllocationObjective::kTotal ? v.sum : v.primary + balance_ * v.sum;
  }

  [[nodiscard]] static std::vector<std::vector<std::size_t>> routes_of(const State& s) {
    std::vector<std::vector<std::size_t>> out;
    out.reserve(s.routes.size());
    for (const auto& route : s.routes) out.push_back(route.tasks);
    return out;
  }

  // The nearest tasks of each pool task (by robot 0's legs into it), nearest first.
  void build_neighbours() {
    const std::size_t k = std::min(kNeighbours, pool_.size() - 1);
    neighbours_.assign(p_.n_tasks, {});
    std::vector<std::pair<double, std::size_t>> others;
    for (const std::size_t a : pool_) {
      others.clear();
      for (const std::size_t b : pool_) {
        if (b != a) others.emplace_back(p_.legs(0, b, a), b);
      }
      const auto kth = others.begin() + static_cast<std::ptrdiff_t>(k);
      std::nth_element(others.begin(), kth, others.end());
      std::sort(others.begin(), kth);
      for (auto it = others.begin(); it != kth; ++it) neighbours_[a].push_back(it->second);
    }
  }

  // Removes strings of consecutive tasks from routes near a random task into `removed_`.
  void ruin(State& s) {
    removed_.clear();
    std::size_t used_routes = 0;
    for (const auto& route : s.routes) used_routes += route.tasks.empty() ? 0 : 1;
    const double mean_length = static_cast<double>(pool_.size()) /
                               static_cast<double>(std::max<std::size_t>(used_routes, 1));
    const double max_string = std::min(static_cast<double>(kMaxString), mean_length);
    const double max_strings = 4.0 * kMeanRemoved / (1.0 + max_string) - 1.0;
    const std::size_t strings =
        1 + rng_.below(static_cast<std::size_t>(std::max(max_strings, 1.0)));
    std::size_t seed = pool_[rng_.below(pool_.size())];
    if (p_.objective == AllocationObjective::kMakespan && rng_.below(2) == 0) {
      // Half the time start from the route that sets the makespan.
      std::size_t crit = 0;
      for (std::size_t r = 1; r < s.routes.size(); ++r) {
        if (s.routes[r].value > s.routes[crit].value) crit = r;
      }
      const auto& tasks = s.routes[crit].tasks;
      if (!tasks.empty()) seed = tasks[rng_.below(tasks.size())];
    }
    ruined_.clear();
    const auto visit = [&](std::size_t c) {
      const std::size_t r = s.route_of[c];
      if (r == kNone || std::find(ruined_.begin(), ruined_.end(), r) != ruined_.end()) return;
      touch(s, r);
      auto& tasks = s.routes[r].tasks;
      const std::size_t pos = s.position[c];
      const std::size_t longest = std::min(tasks.size(), static_cast<std::size_t>(max_string));
      const std::size_t length = 1 + rng_.below(std::max<std::size_t>(longest, 1));
      const std::size_t lo = pos + 1 >= length ? pos + 1 - length : 0;
      const std::size_t hi = std::min(pos, tasks.size() - length);
      const std::size_t first = lo + rng_.below(hi - lo + 1);
      for (std::size_t k = first; k < first + length; ++k) {
        removed_.push_back(tasks[k]);
        s.route_of[tasks[k]] = kNone;
      }
      tasks.erase(tasks.begin() + static_cast<std::ptrdiff_t>(first),
                  tasks.begin() + static_cast<std::ptrdiff_t>(first + length));
      refresh(s.routes[r], r, s.position);
      ruined_.push_back(r);
    };
    visit(seed);
    for (const std::size_t c : neighbours_[seed]) {
      if (ruined_.size() >= strings) break;
      visit(c);
    }
  }

  // Reinserts `removed_` in one of the SISR orders; false when a task fits nowhere.
  bool recreate(State& s) {
    const std::size_t order = rng_.below(11);
    if (order < 4) {
      for (std::size_t i = removed_.size(); i > 1; --i)
        std::swap(removed_[i - 1], removed_[rng_.below(i)]);
    } else if (order < 8) {
      std::sort(removed_.begin(), removed_.end(), [&](std::size_t a, std::size_t b) {
        return p_.tasks[a].duration > p_.tasks[b].duration ||
               (p_.tasks[a].duration == p_.tasks[b].duration && a < b);
      });
    } else {
      const bool far = order < 10;
      std::sort(removed_.begin(), removed_.end(), [&](std::size_t a, std::size_t b) {
        const double da = nearest_start(a);
        const double db = nearest_start(b);
        if (da != db) return far ? da > db : da < db;
        return a < b;
      });
    }
    double max_value = 0.0;
    for (const auto& route : s.routes) max_value = std::max(max_value, route.value);
    const bool makespan = p_.objective == AllocationObjective::kMakespan;
    for (const std::size_t t : removed_) {
      const double d = p_.tasks[t].duration;
      const double w = p_.weight[t];
      double best_key = kInf;
      std::size_t best_r = kNone;
      std::size_t best_at = 0;
      const auto try_at = [&](std::size_t r, std::size_t k) {
        if (rng_.unit() < kBlinkRate) return;
        const Route& route = s.routes[r];
        const std::size_t n = route.tasks.size();
        const std::size_t prev = k == 0 ? kNone : route.tasks[k - 1];
        const std::size_t next = k < n ? route.tasks[k] : kNone;
        const double in = p_.link(r, prev, t);
        const double added = in + d + p_.link(r, t, next) - p_.link(r, prev, next);
        const double arrival = (k == 0 ? 0.0 : route.depart[k - 1]) + in;
        const double delta = added + w * arrival + added * route.later[k];
        const double key =
            makespan ? std::max(0.0, route.value + delta - max_value) + balance_ * delta : delta;
        if (key < best_key) {
          best_key = key;
          best_r = r;
          best_at = k;
        }
      };
      if (full_scan_) {
        for (std::size_t r = 0; r < s.routes.size(); ++r) {
          if (p_.entry_cost(r, t) == kInf) continue;
          for (std::size_t k = 0; k <= s.routes[r].tasks.size(); ++k) try_at(r, k);
        }
      } else {
        // Large missions: next to the nearest tasks, and at either end of every route.
        const auto& near = neighbours_[t];
        for (std::size_t i = 0; i < std::min(near.size(), kInsertNeighbours); ++i) {
          const std::size_t r = s.route_of[near[i]];
          if (r == kNone || p_.entry_cost(r, t) == kInf) continue;
          const std::size_t at = s.position[near[i]];
          try_at(r, at);
          try_at(r, at + 1);
        }
        for (std::size_t r = 0; r < s.routes.size(); ++r) {
          if (p_.entry_cost(r, t) == kInf) continue;
          try_at(r, 0);
          if (!s.routes[r].tasks.empty()) try_at(r, s.routes[r].tasks.size());
        }
      }
      if (best_r == kNone || !std::isfinite(best_key)) return false;
      touch(s, best_r);
      Route& route = s.routes[best_r];
      route.tasks.insert(route.tasks.begin() + static_cast<std::ptrdiff_t>(best_at), t);
      s.route_of[t] = best_r;
      refresh(route, best_r, s.position);
      max_value = std::max(max_value, route.value);
    }
    return true;
  }

  [[nodiscard]] double nearest_start(std::size_t t) const {
    double best = kInf;
    for (std::size_t r = 0; r < p_.n_robots; ++r) best = std::min(best, p_.entry_cost(r, t));
    return best;
  }

  const Problem<Legs>& p_;
  const AllocationOptions& options_;
  SplitMix64 rng_;
  State current_;
  std::vector<std::size_t> pool_;  // the tasks the construction allocated
  std::vector<std::vector<std::size_t>> neighbours_;
  std::vector<std::size_t> removed_;
  std::vector<std::size_t> ruined_;
  std::vector<Route> backup_;       // per robot: its route before this iteration's changes
  std::vector<bool> touched_;       // per robot: backed up in this iteration
  std::vector<std::size_t> saved_;  // the robots backed up in this iteration
  double balance_{0.0};
  bool full_scan_{true};
};

// The exact optimum over the tasks of `routes` (task indices), nullopt when none is finite.
template <typename Legs>
std::optional<std::vector<std::vector<std::size_t>>> exact_routes(
    const Problem<Legs>& p, const std::vector<std::size_t>& pool) {
  ExactProblem e;
  e.robots = p.n_robots;
  e.m = pool.size();
  e.objective = p.objective;
  const std::size_t m = e.m;
  e.entry.resize(e.robots * m);
  e.home.resize(e.robots * m);
  e.legs.resize(e.robots * m * m);
  for (std::size_t a = 0; a < m; ++a) {
    e.duration.push_back(p.tasks[pool[a]].duration);
    e.weight.push_back(p.weight[pool[a]]);
  }
  for (std::size_t r = 0; r < e.robots; ++r) {
    for (std::size_t a = 0; a < m; ++a) {
      e.entry[r * m + a] = p.entry_cost(r, pool[a]);
      e.home[r * m + a] = p.link(r, pool[a], kNone);
      for (std::size_t b = 0; b < m; ++b) {
        e.legs[(r * m + a) * m + b] = a == b ? kInf : p.link(r, pool[a], pool[b]);
      }
    }
  }
  auto routes = solve_exact(e);
  if (!routes) return std::nullopt;
  for (auto& route : *routes) {
    for (auto& t : route) t = pool[t];
  }
  return routes;
}

template <typename Legs>
Allocation run(const std::vector<AllocationRobot>& robots, const std::vector<AllocationTask>& tasks,
               const TravelCost& costs, Legs legs, const AllocationOptions& options) {
  const std::size_t n_robots = robots.size();
  const std::size_t n_tasks = tasks.size();
  const bool closed = options.route_end == RouteEnd::kClosed;
  Problem<Legs> p{tasks,
                  n_robots,
                  n_tasks,
                  std::vector<double>(n_robots * n_tasks, kInf),
                  std::vector<double>(closed ? n_robots * n_tasks : 0, kInf),
                  {},
                  legs,
                  options.objective};
  for (const auto& t : tasks)
    p.weight.push_back(options.priority_weight * std::max(t.priority, 0.0));
  for (std::size_t r = 0; r < n_robots; ++r) {
    for (std::size_t t = 0; t < n_tasks; ++t) {
      if (!platform_fits(robots[r], tasks[t]) || !capabilities_fit(robots[r], tasks[t])) continue;
      const auto v = costs.robot_to_task(r, t);
      if (!v) continue;
      require_travel(*v, "robot_to_task", r, t, kNone);
      if (closed) {
        const auto back = costs.task_to_home(r, t);
        if (!back) continue;  // a task it could not come back from is one it cannot do
        require_travel(*back, "task_to_home", r, t, kNone);
        p.home[r * n_tasks + t] = *back;
      }
      p.entry[r * n_tasks + t] = *v;
    }
  }
  Allocator<Legs> allocator(p, options);
  allocator.construct();
  std::vector<std::vector<std::size_t>> routes = allocator.routes();
  std::vector<std::size_t> pool;
  for (const auto& route : routes) pool.insert(pool.end(), route.begin(), route.end());
  std::sort(pool.begin(), pool.end());

  const auto objective_of = [&](const std::vector<std::vector<std::size_t>>& rs) {
    std::vector<double> values;
    for (std::size_t r = 0; r < rs.size(); ++r) values.push_back(p.evaluate(r, rs[r]).value);
    return p.primary(values);
  };
  // The relocate / swap moves lower the makespan of route costs: with that objective only.
  const bool moves =
      options.objective == AllocationObjective::kMakespan && options.priority_weight == 0.0;
  bool optimal = false;
  if (n_robots > 0 && !pool.empty() &&
      exact_work(n_robots, pool.size()) <= options.exact_work_limit) {
    if (moves) {
      allocator.improve();
      routes = allocator.routes();
    }
    if (auto exact = exact_routes(p, pool)) {
      optimal = true;
      const double found = objective_of(*exact);
      // Keep the construction's allocation (and its tie-breaks) when it is as good.
      if (objective_of(routes) > found + kRelativeEpsilon * std::max(1.0, found)) {
        routes = std::move(*exact);
      }
    }
  } else {
    // The moves first, so that the search (which keeps the best it saw) never ends above them.
    if (moves) allocator.improve();
    if (options.search_iterations > 0) {
      allocator.adopt(Search<Legs>(p, options, allocator.routes()).run());
      if (moves) allocator.improve();
    }
    routes = allocator.routes();
  }

  Allocation out;
  std::vector<bool> assigned(n_tasks, false);
  std::vector<double> values;
  for (std::size_t r = 0; r < n_robots; ++r) {
    RobotRoute route;
    route.robot_id = robots[r].id;
    for (const std::size_t t : routes[r]) {
      route.task_ids.push_back(tasks[t].id);
      assigned[t] = true;
    }
    const RouteCost cost = p.evaluate(r, routes[r]);
    route.finish = cost.finish;
    values.push_back(cost.value);
    out.makespan = std::max(out.makespan, route.finish);
    out.total_cost += route.finish;
    out.routes.push_back(std::move(route));
  }
  out.objective = p.primary(values);
  out.optimal = optimal;
  for (std::size_t t = 0; t < n_tasks; ++t) {
    if (assigned[t]) continue;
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
    : MatrixTravelCost(robot_to_task, std::move(task_to_task), robot_to_task) {}

MatrixTravelCost::MatrixTravelCost(Eigen::MatrixXd robot_to_task, Eigen::MatrixXd task_to_task,
                                   Eigen::MatrixXd task_to_home)
    : entry_(std::move(robot_to_task)),
      between_(std::move(task_to_task)),
      home_(std::move(task_to_home)) {
  if (between_.rows() != between_.cols() || between_.rows() != entry_.cols()) {
    throw std::invalid_argument(
        "travel cost matrix task_to_task must be square with one row per column of "
        "robot_to_task (tasks), got " +
        std::to_string(between_.rows()) + " x " + std::to_string(between_.cols()) + " for " +
        std::to_string(entry_.cols()) + " tasks");
  }
  if (home_.rows() != entry_.rows() || home_.cols() != entry_.cols()) {
    throw std::invalid_argument(
        "travel cost matrix task_to_home must be the shape of robot_to_task (" +
        std::to_string(entry_.rows()) + " x " + std::to_string(entry_.cols()) + "), got " +
        std::to_string(home_.rows()) + " x " + std::to_string(home_.cols()));
  }
  internal::require_matrix(entry_, "robot_to_task");
  internal::require_matrix(between_, "task_to_task");
  internal::require_matrix(home_, "task_to_home");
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

std::optional<double> MatrixTravelCost::task_to_home(std::size_t robot, std::size_t task) const {
  const double v = home_(static_cast<Eigen::Index>(robot), static_cast<Eigen::Index>(task));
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
