#include "allocation_exact.hpp"

#include <bit>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace adit::core::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxTasks = 20;

// An objective value and its tie-break (the sum of route values).
struct Value {
  double primary{kInf};
  double secondary{kInf};
  [[nodiscard]] bool operator<(const Value& o) const {
    return primary < o.primary || (primary == o.primary && secondary < o.secondary);
  }
};

// Best route of one robot for every subset of the tasks: value, first task, and the task after
// each one (Held and Karp 1962, run backwards so that arrival-time weights stay exact).
struct RouteTable {
  std::vector<double> value;        // per subset
  std::vector<std::uint8_t> first;  // per subset
  std::vector<std::uint8_t> next;   // per subset x task
};

RouteTable route_table(const ExactProblem& p, std::size_t r, const std::vector<double>& wsum) {
  const std::size_t m = p.m;
  const std::size_t n_sets = std::size_t{1} << m;
  RouteTable out;
  out.value.assign(n_sets, kInf);
  out.first.assign(n_sets, 0);
  out.next.assign(n_sets * m, 0);
  // tail[S * m + f]: least value of a route through S starting at f, counted from the arrival
  // at f (its duration, the legs after it, and the weighted arrivals after it).
  std::vector<double> tail(n_sets * m, kInf);
  std::vector<double> leave(m * m);  // duration of `from` + leg from -> to
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = 0; b < m; ++b) {
      leave[a * m + b] = p.duration[a] + p.legs[(r * m + a) * m + b];
    }
  }
  out.value[0] = 0.0;
  for (std::size_t set = 1; set < n_sets; ++set) {
    double best_route = kInf;
    for (std::size_t bits = set; bits != 0; bits &= bits - 1) {
      const auto f = static_cast<std::size_t>(std::countr_zero(bits));
      const std::size_t rest = set ^ (std::size_t{1} << f);
      double best = kInf;
      std::size_t best_next = 0;
      if (rest == 0) {
        best = p.duration[f] + p.home[r * m + f];
      } else {
        const double factor = 1.0 + wsum[rest];
        for (std::size_t nb = rest; nb != 0; nb &= nb - 1) {
          const auto n = static_cast<std::size_t>(std::countr_zero(nb));
          const double v = leave[f * m + n] * factor + tail[rest * m + n];
          if (v < best) {
            best = v;
            best_next = n;
          }
        }
      }
      tail[set * m + f] = best;
      out.next[set * m + f] = static_cast<std::uint8_t>(best_next);
      const double route = p.entry[r * m + f] * (1.0 + wsum[set]) + best;
      if (route < best_route) {
        best_route = route;
        out.first[set] = static_cast<std::uint8_t>(f);
      }
    }
    out.value[set] = best_route;
  }
  return out;
}

}  // namespace

std::size_t exact_work(std::size_t robots, std::size_t m) {
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();
  if (m > kMaxTasks) return kMax;
  std::size_t pow3 = 1;
  for (std::size_t i = 0; i < m; ++i) pow3 *= 3;
  const std::size_t per_robot = pow3 + m * m * (std::size_t{1} << m);
  if (robots != 0 && per_robot > kMax / robots) return kMax;
  return robots * per_robot;
}

std::optional<std::vector<std::vector<std::size_t>>> solve_exact(const ExactProblem& p) {
  const std::size_t m = p.m;
  if (m > kMaxTasks || p.robots == 0) {
    throw std::invalid_argument("exact allocation needs 1 or more robots and at most 20 tasks");
  }
  const std::size_t n_sets = std::size_t{1} << m;
  const std::size_t full = n_sets - 1;
  std::vector<double> wsum(n_sets, 0.0);
  for (std::size_t set = 1; set < n_sets; ++set) {
    wsum[set] = wsum[set & (set - 1)] + p.weight[static_cast<std::size_t>(std::countr_zero(set))];
  }
  std::vector<RouteTable> tables;
  tables.reserve(p.robots);
  for (std::size_t r = 0; r < p.robots; ++r) tables.push_back(route_table(p, r, wsum));

  // best[S]: the best split of S over robots 0..k; choice[k][S]: the subset robot k takes.
  const bool makespan = p.objective == AllocationObjective::kMakespan;
  std::vector<Value> best(n_sets);
  for (std::size_t set = 0; set < n_sets; ++set) {
    best[set] = {tables[0].value[set], tables[0].value[set]};
  }
  std::vector<std::vector<std::uint32_t>> choice(p.robots);
  std::vector<Value> next(n_sets);
  for (std::size_t k = 1; k < p.robots; ++k) {
    const std::vector<double>& own = tables[k].value;
    choice[k].assign(n_sets, 0);
    const std::size_t lowest = k + 1 == p.robots ? full : 0;  // the last robot: all tasks only
    for (std::size_t set = lowest; set < n_sets; ++set) {
      Value b;
      std::size_t pick = 0;
      for (std::size_t sub = set;; sub = (sub - 1) & set) {
        const double g = own[sub];
        if (!makespan || g <= b.primary) {
          const Value& rest = best[set ^ sub];
          const Value v = makespan ? Value{std::max(rest.primary, g), rest.secondary + g}
                                   : Value{rest.primary + g, rest.primary + g};
          if (v < b) {
            b = v;
            pick = sub;
          }
        }
        if (sub == 0) break;
      }
      next[set] = b;
      choice[k][set] = static_cast<std::uint32_t>(pick);
    }
    std::swap(best, next);
  }
  if (!(best[full].primary < kInf)) return std::nullopt;

  std::vector<std::vector<std::size_t>> routes(p.robots);
  std::size_t left = full;
  for (std::size_t k = p.robots; k-- > 0;) {
    std::size_t own = k == 0 ? left : choice[k][left];
    left ^= own;
    const RouteTable& table = tables[k];
    if (own == 0) continue;
    std::size_t at = table.first[own];
    while (own != 0) {
      routes[k].push_back(at);
      const std::size_t after = table.next[own * m + at];
      own ^= std::size_t{1} << at;
      at = after;
    }
  }
  return routes;
}

}  // namespace adit::core::internal
