#include "adit/core/tour.hpp"

#include "split_mix.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace adit::core {
namespace internal {
namespace {

// Candidate moves only join a node to one of its nearest neighbours.
constexpr std::size_t kNeighbours = 10;
// Or-opt moves segments of up to this many nodes.
constexpr std::size_t kMaxSegment = 3;
// Annealing temperatures, as multiples of the typical nearest-neighbour cost.
constexpr double kStartTemperature = 1.0;
constexpr double kEndTemperature = 0.03;
// Temperature and clock are refreshed every this many move trials.
constexpr std::uint64_t kScheduleStride = 256;
// Iterated local search after the annealing: double-bridge kicks per node, each within a
// window of this many positions.
constexpr std::uint64_t kKicksPerNode = 8;
constexpr std::size_t kKickWindow = 50;
// Improvements smaller than this (relative to the cost scale) are treated as none.
constexpr double kRelativeEpsilon = 1e-12;

using Clock = std::chrono::steady_clock;

// Maps 32 random bits onto [0, k) (Lemire's multiply-shift), for k < 2^32.
[[nodiscard]] std::size_t below(std::uint64_t bits32, std::size_t k) {
  return static_cast<std::size_t>((bits32 * k) >> 32U);
}

// A cycle through the nodes of a symmetric cost matrix, improved in place by simulated
// annealing and local search. Array representation: `tour_[k]` is the k-th node, `pos_` its
// inverse.
class CycleSolver {
 public:
  // `first` is where the nearest-neighbour start tour begins.
  CycleSolver(const TourCostMatrix& costs, const TourOptions& options, std::size_t first)
      : c_(costs), n_(costs.size()), options_(options), rng_(options.seed) {
    nearest_neighbour_start(first);
    if (n_ < 4) return;  // every cycle of up to 3 nodes is optimal
    build_neighbours();
    scale_ = cost_scale();
    eps_ = kRelativeEpsilon * std::max(scale_, 1.0);
  }

  // Anneals (keeping the best cycle seen), then polishes it; returns the annealing trials.
  std::uint64_t run() {
    if (n_ < 4) return 0;
    timed_ = std::isfinite(options_.time_cap_s);
    if (timed_) {
      deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(options_.time_cap_s));
    }
    const std::uint64_t iterations = anneal();
    polish();
    return iterations;
  }

  // True when the safety cap cut the search short.
  [[nodiscard]] bool time_capped() const { return time_capped_; }

  [[nodiscard]] const std::vector<std::size_t>& cycle() const { return tour_; }

 private:
  [[nodiscard]] double cost(std::size_t a, std::size_t b) const { return c_(a, b); }
  [[nodiscard]] std::size_t succ(std::size_t a) const { return tour_[(pos_[a] + 1) % n_]; }
  [[nodiscard]] std::size_t pred(std::size_t a) const { return tour_[(pos_[a] + n_ - 1) % n_]; }
  [[nodiscard]] double random_unit() { return rng_.unit(); }

  void build_neighbours() {
    const std::size_t k = std::min(kNeighbours, n_ - 1);
    neighbours_.assign(n_, {});
    std::vector<std::size_t> others;
    for (std::size_t a = 0; a < n_; ++a) {
      others.resize(n_);
      std::iota(others.begin(), others.end(), 0);
      others.erase(others.begin() + static_cast<std::ptrdiff_t>(a));
      std::partial_sort(others.begin(), others.begin() + static_cast<std::ptrdiff_t>(k),
                        others.end(), [&](std::size_t x, std::size_t y) {
                          return cost(a, x) < cost(a, y) || (cost(a, x) == cost(a, y) && x < y);
                        });
      neighbours_[a].assign(others.begin(), others.begin() + static_cast<std::ptrdiff_t>(k));
    }
  }

  // Median nearest-neighbour cost: the size of a typical good edge. Falls back to the mean
  // cost when most nodes coincide.
  [[nodiscard]] double cost_scale() const {
    std::vector<double> nearest(n_);
    for (std::size_t a = 0; a < n_; ++a) nearest[a] = cost(a, neighbours_[a].front());
    std::nth_element(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(n_ / 2),
                     nearest.end());
    const double median = nearest[n_ / 2];
    if (median > 0.0) return median;
    double sum = 0.0;
    for (std::size_t a = 0; a < n_; ++a) {
      for (std::size_t b = 0; b < n_; ++b) sum += cost(a, b);
    }
    return sum / static_cast<double>(n_ * n_);
  }

  void nearest_neighbour_start(std::size_t first) {
    std::vector<bool> used(n_, false);
    tour_.clear();
    std::size_t at = first;
    used[first] = true;
    tour_.push_back(first);
    for (std::size_t k = 1; k < n_; ++k) {
      std::size_t best = n_;
      for (std::size_t b = 0; b < n_; ++b) {
        if (!used[b] && (best == n_ || cost(at, b) < cost(at, best))) best = b;
      }
      used[best] = true;
      tour_.push_back(best);
      at = best;
    }
    pos_.assign(n_, 0);
    for (std::size_t k = 0; k < n_; ++k) pos_[tour_[k]] = k;
  }

  [[nodiscard]] double cycle_cost() const {
    double total = 0.0;
    for (std::size_t k = 0; k < n_; ++k) total += cost(tour_[k], tour_[(k + 1) % n_]);
    return total;
  }

  // Reverses the cyclic run of positions i..j (forward), or the complementary run when that is
  // shorter: both give the same cycle.
  void reverse_run(std::size_t i, std::size_t j) {
    std::size_t len = (j + n_ - i) % n_ + 1;
    if (2 * len > n_) {
      const std::size_t ni = (j + 1) % n_;
      j = (i + n_ - 1) % n_;
      i = ni;
      len = n_ - len;
    }
    for (std::size_t s = 0; s < len / 2; ++s) {
      const std::size_t pi = (i + s) % n_;
      const std::size_t pj = (j + n_ - s) % n_;
      std::swap(tour_[pi], tour_[pj]);
      pos_[tour_[pi]] = pi;
      pos_[tour_[pj]] = pj;
    }
  }

  // 2-opt: removes edges (x, y) and (u, v), adds (x, u) and (y, v), where y and v follow x
  // and u in the same direction (both successors or both predecessors).
  void two_opt(std::size_t x, std::size_t y, std::size_t u) {
    if (succ(x) == y) {
      reverse_run(pos_[y], pos_[u]);
    } else {
      reverse_run(pos_[u], pos_[y]);
    }
  }

  // Or-opt: moves the run of `len` nodes starting at position `first` between node `c` and
  // its successor, reversed or not, by shifting the shorter side of the cycle.
  void move_segment(std::size_t first, std::size_t len, std::size_t c, bool reversed) {
    std::size_t seg[kMaxSegment];
    for (std::size_t s = 0; s < len; ++s) seg[s] = tour_[(first + s) % n_];
    if (reversed) std::reverse(seg, seg + len);
    const std::size_t after = (first + len) % n_;                 // position of the old successor
    const std::size_t between = (pos_[c] + n_ - after) % n_ + 1;  // nodes from there to c
    std::size_t place = 0;
    if (between <= n_ - len - between) {
      for (std::size_t s = 0; s < between; ++s) {
        const std::size_t to = (first + s) % n_;
        tour_[to] = tour_[(first + len + s) % n_];
        pos_[tour_[to]] = to;
      }
      place = (first + between) % n_;
    } else {
      const std::size_t rest = n_ - len - between;  // nodes from c's successor to the predecessor
      for (std::size_t s = 0; s < rest; ++s) {
        const std::size_t to = (first + len - 1 - s + n_) % n_;
        tour_[to] = tour_[(first + n_ - 1 - s) % n_];
        pos_[tour_[to]] = to;
      }
      place = (first + n_ - rest) % n_;
    }
    for (std::size_t s = 0; s < len; ++s) {
      const std::size_t to = (place + s) % n_;
      tour_[to] = seg[s];
      pos_[seg[s]] = to;
    }
  }

  // An or-opt candidate: the run at positions first..first+len-1 inserted between c and d.
  struct SegmentMove {
    std::size_t first{0};
    std::size_t len{0};
    std::size_t c{0};
    bool reversed{false};
    double delta{0.0};
  };

  // Evaluates moving the run of `len` nodes that has `a` at one end (`a_first`: a is its first
  // node in tour order) next to node `b`, on the side of `b` given by `after_b`. Returns false
  // when the move is not a proper one.
  [[nodiscard]] bool evaluate_segment(std::size_t a, std::size_t len, bool a_first, std::size_t b,
                                      bool after_b, SegmentMove& move) const {
    if (len + 3 > n_) return false;
    const std::size_t first = a_first ? pos_[a] : (pos_[a] + n_ - (len - 1)) % n_;
    const auto inside = [&](std::size_t node) { return (pos_[node] + n_ - first) % n_ < len; };
    const std::size_t c = after_b ? b : pred(b);
    const std::size_t d = after_b ? succ(b) : b;
    if (inside(c) || inside(d)) return false;
    const std::size_t s1 = tour_[first];
    const std::size_t s2 = tour_[(first + len - 1) % n_];
    const std::size_t p = pred(s1);
    const std::size_t nx = succ(s2);
    const double removed = cost(p, s1) + cost(s2, nx) + cost(c, d);
    const double forward = cost(c, s1) + cost(s2, d);
    const double backward = cost(c, s2) + cost(s1, d);
    move = {first, len, c, backward < forward, cost(p, nx) + std::min(forward, backward) - removed};
    return true;
  }

  [[nodiscard]] double temperature(double progress) const {
    const double t0 = kStartTemperature * scale_;
    return t0 * std::pow(kEndTemperature / kStartTemperature, std::min(progress, 1.0));
  }

  [[nodiscard]] bool accept(double delta, double t) {
    if (delta <= 0.0) return true;
    return t > 0.0 && random_unit() < std::exp(-delta / t);
  }

  // Checked every kScheduleStride trials: the safety cap has passed.
  [[nodiscard]] bool out_of_time() {
    if (timed_ && !time_capped_ && Clock::now() >= deadline_) time_capped_ = true;
    return time_capped_;
  }

  // Anneals for the iteration budget on a schedule of the trial count alone.
  std::uint64_t anneal() {
    double current = cycle_cost();
    double best = current;
    std::vector<std::size_t> best_tour = tour_;
    double t = temperature(0.0);
    std::uint64_t it = 0;
    for (; it < options_.max_iterations; ++it) {
      if (it % kScheduleStride == 0) {
        if (out_of_time()) break;
        t = temperature(static_cast<double>(it) / static_cast<double>(options_.max_iterations));
      }
      // One draw picks the node and its neighbour, another the kind of move.
      const std::uint64_t pick = rng_.next();
      const std::size_t a = below(pick >> 32U, n_);
      const auto& near = neighbours_[a];
      const std::size_t b = near[below(pick & 0xffffffffULL, near.size())];
      const std::uint64_t kind = rng_.next();
      const bool side = (kind & 2U) != 0;
      if ((kind & 1U) != 0) {
        // 2-opt joining a and b, on the successor or the predecessor side.
        const bool forward = side;
        const std::size_t y = forward ? succ(a) : pred(a);
        const std::size_t v = forward ? succ(b) : pred(b);
        if (b == y || v == a) continue;
        const double delta = cost(a, b) + cost(y, v) - cost(a, y) - cost(b, v);
        if (!accept(delta, t)) continue;
        two_opt(a, y, b);
        current += delta;
      } else {
        SegmentMove move;
        const std::size_t len = 1 + below(kind >> 32U, kMaxSegment);
        if (!evaluate_segment(a, len, side, b, (kind & 4U) != 0, move)) {
          continue;
        }
        if (!accept(move.delta, t)) continue;
        move_segment(move.first, move.len, move.c, move.reversed);
        current += move.delta;
      }
      if (current < best - eps_) {
        best = current;
        best_tour = tour_;
      }
    }
    tour_ = std::move(best_tour);
    for (std::size_t k = 0; k < n_; ++k) pos_[tour_[k]] = k;
    return it;
  }

  // First-improvement 2-opt and or-opt over the neighbour lists, starting from the nodes in
  // `queue` and waking the nodes whose surroundings change (don't-look bits), until no move
  // improves. Returns the change of the cycle cost (<= 0).
  double local_search(std::vector<std::size_t> queue) {
    std::vector<bool> queued(n_, false);
    for (const std::size_t node : queue) queued[node] = true;
    const auto wake = [&](std::size_t node) {
      if (!queued[node]) {
        queued[node] = true;
        queue.push_back(node);
      }
    };
    double change = 0.0;
    std::vector<std::size_t> touched;
    std::size_t head = 0;
    while (head < queue.size()) {
      const std::size_t a = queue[head++];
      queued[a] = false;
      double delta = improve_two_opt(a, touched);
      if (delta == 0.0) delta = improve_or_opt(a, touched);
      if (delta < 0.0) {
        change += delta;
        for (const std::size_t node : touched) wake(node);
        wake(a);
      }
      if (head > n_ && 2 * head > queue.size()) {
        queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(head));
        head = 0;
      }
    }
    return change;
  }

  // Applies the first improving 2-opt move that joins `a` to a near neighbour; returns its
  // delta (0 when none) and the other nodes whose edges changed in `touched`.
  double improve_two_opt(std::size_t a, std::vector<std::size_t>& touched) {
    for (const bool forward : {true, false}) {
      const std::size_t y = forward ? succ(a) : pred(a);
      const double d_ay = cost(a, y);
      for (const std::size_t b : neighbours_[a]) {
        if (cost(a, b) >= d_ay - eps_) break;
        const std::size_t v = forward ? succ(b) : pred(b);
        if (b == y || v == a) continue;
        const double delta = cost(a, b) + cost(y, v) - d_ay - cost(b, v);
        if (delta < -eps_) {
          two_opt(a, y, b);
          touched = {y, b, v};
          return delta;
        }
      }
    }
    return 0.0;
  }

  // Applies the first improving or-opt move of a run ending at `a` next to a near neighbour;
  // returns its delta (0 when none) and the nodes whose edges changed in `touched`.
  double improve_or_opt(std::size_t a, std::vector<std::size_t>& touched) {
    for (std::size_t len = 1; len <= kMaxSegment; ++len) {
      for (const bool a_first : {true, false}) {
        if (len == 1 && !a_first) continue;
        for (const std::size_t b : neighbours_[a]) {
          for (const bool after_b : {true, false}) {
            SegmentMove move;
            if (!evaluate_segment(a, len, a_first, b, after_b, move) || move.delta >= -eps_) {
              continue;
            }
            const std::size_t s1 = tour_[move.first];
            const std::size_t s2 = tour_[(move.first + len - 1) % n_];
            touched = {pred(s1), succ(s2), s1, s2, move.c, succ(move.c)};
            move_segment(move.first, move.len, move.c, move.reversed);
            return move.delta;
          }
        }
      }
    }
    return 0.0;
  }

  // Double bridge within a window of the cycle: A B C D -> A C B D, with B and C short runs
  // after a random position. Returns the cost change and the six nodes at the new joins.
  double double_bridge(std::vector<std::size_t>& touched) {
    // B and C hold 1 .. window/2 nodes each, so A and D keep at least 2 (n >= 8).
    const std::size_t window = std::min(n_ - 2, kKickWindow);
    const std::uint64_t r = rng_.next();
    const std::size_t p1 = below(r >> 32U, n_);
    const std::size_t lb = 1 + below(r & 0xffffffffULL, window / 2);
    const std::size_t lc = 1 + below(rng_.next() >> 32U, window / 2);
    const auto at = [&](std::size_t k) { return tour_[(p1 + k) % n_]; };
    const std::size_t a_end = at(0);
    const std::size_t b_first = at(1);
    const std::size_t b_last = at(lb);
    const std::size_t c_first = at(lb + 1);
    const std::size_t c_last = at(lb + lc);
    const std::size_t d_first = at(lb + lc + 1);
    const double delta = cost(a_end, c_first) + cost(c_last, b_first) + cost(b_last, d_first) -
                         cost(a_end, b_first) - cost(b_last, c_first) - cost(c_last, d_first);
    std::vector<std::size_t> moved;
    moved.reserve(lb + lc);
    for (std::size_t k = lb + 1; k <= lb + lc; ++k) moved.push_back(at(k));
    for (std::size_t k = 1; k <= lb; ++k) moved.push_back(at(k));
    for (std::size_t k = 0; k < moved.size(); ++k) {
      const std::size_t to = (p1 + 1 + k) % n_;
      tour_[to] = moved[k];
      pos_[moved[k]] = to;
    }
    touched = {a_end, b_first, b_last, c_first, c_last, d_first};
    return delta;
  }

  // Local search to a local optimum, then double-bridge kicks each followed by local search,
  // kept when they lower the cost (iterated local search).
  void polish() {
    local_search(tour_);
    if (n_ < 8) return;
    std::vector<std::size_t> saved;
    std::vector<std::size_t> touched;
    const std::uint64_t kicks = kKicksPerNode * n_;
    for (std::uint64_t k = 0; k < kicks; ++k) {
      if (k % kScheduleStride == 0 && out_of_time()) break;
      saved = tour_;
      double delta = double_bridge(touched);
      delta += local_search(touched);
      if (delta < -eps_) continue;
      tour_.swap(saved);
      for (std::size_t i = 0; i < n_; ++i) pos_[tour_[i]] = i;
    }
  }

  const TourCostMatrix& c_;
  std::size_t n_;
  TourOptions options_;
  SplitMix64 rng_;
  bool timed_{false};
  Clock::time_point deadline_{};
  bool time_capped_{false};
  std::vector<std::vector<std::size_t>> neighbours_;
  double scale_{1.0};
  double eps_{0.0};
  std::vector<std::size_t> tour_;
  std::vector<std::size_t> pos_;
};

[[nodiscard]] double order_cost(const TourCostMatrix& costs, const std::vector<std::size_t>& order,
                                bool closed) {
  double total = 0.0;
  for (std::size_t k = 1; k < order.size(); ++k) total += costs(order[k - 1], order[k]);
  if (closed && order.size() > 1) total += costs(order.back(), order.front());
  return total;
}

void require_cost(double v, std::size_t i, std::size_t j) {
  if (!std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument("tour cost(" + std::to_string(i) + ", " + std::to_string(j) +
                                ") must be finite and >= 0, got " + std::to_string(v));
  }
}

}  // namespace
}  // namespace internal

TourCostMatrix::TourCostMatrix(std::size_t n) : n_(n), costs_(n * n, 0.0) {
  if (n == 0) throw std::invalid_argument("tour cost matrix size must be >= 1 node, got 0");
}

TourCostMatrix::TourCostMatrix(std::size_t n, const NodeCostFn& cost) : TourCostMatrix(n) {
  if (!cost) throw std::invalid_argument("tour cost function must not be empty");
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double v = cost(i, j);
      internal::require_cost(v, i, j);
      costs_[i * n + j] = v;
      costs_[j * n + i] = v;
    }
  }
}

TourCostMatrix TourCostMatrix::euclidean(const Path& points) {
  require_valid_path(points, "tour points");
  TourCostMatrix m(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const double v = (points[i] - points[j]).norm();
      m.costs_[i * m.n_ + j] = v;
      m.costs_[j * m.n_ + i] = v;
    }
  }
  return m;
}

void TourOptions::validate() const {
  if (max_iterations == 0) {
    throw std::invalid_argument("tour options max_iterations must be > 0, got 0");
  }
  if (std::isnan(time_cap_s) || time_cap_s <= 0.0) {
    throw std::invalid_argument(
        "tour options time_cap_s must be > 0 s (or infinity for none), got " +
        std::to_string(time_cap_s));
  }
}

Tour solve_closed_tour(const TourCostMatrix& costs, const TourOptions& options) {
  options.validate();
  internal::CycleSolver solver(costs, options, 0);
  Tour tour;
  tour.iterations = solver.run();
  tour.time_capped = solver.time_capped();
  const auto& cycle = solver.cycle();
  const auto zero = std::find(cycle.begin(), cycle.end(), std::size_t{0});
  tour.order.assign(zero, cycle.end());
  tour.order.insert(tour.order.end(), cycle.begin(), zero);
  tour.cost = internal::order_cost(costs, tour.order, true);
  return tour;
}

Tour solve_open_tour(const TourCostMatrix& costs, std::size_t start, const TourOptions& options) {
  options.validate();
  const std::size_t n = costs.size();
  if (start >= n) {
    throw std::invalid_argument("open tour start must be a node index < " + std::to_string(n) +
                                ", got " + std::to_string(start));
  }
  // A closed tour over the nodes plus a dummy node that costs 0 to `start` and more than any
  // open path to every other node: the optimal cycle enters the dummy from `start`, and cutting
  // it there leaves the optimal open path from `start`.
  double max_cost = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) max_cost = std::max(max_cost, costs(i, j));
  }
  const double big = static_cast<double>(n) * max_cost + 1.0;
  const TourCostMatrix with_dummy(n + 1, [&](std::size_t i, std::size_t j) {
    if (j == n) return i == start ? 0.0 : big;
    return costs(i, j);
  });
  // Starting from the dummy puts `start` next to it; the annealing keeps the best cycle, which
  // never costs the dummy twice.
  internal::CycleSolver solver(with_dummy, options, n);
  Tour tour;
  tour.iterations = solver.run();
  tour.time_capped = solver.time_capped();
  const auto& cycle = solver.cycle();
  const std::size_t m = cycle.size();
  const std::size_t at =
      static_cast<std::size_t>(std::find(cycle.begin(), cycle.end(), start) - cycle.begin());
  // Walk away from the dummy.
  const bool dummy_next = cycle[(at + 1) % m] == n;
  for (std::size_t s = 0; s + 1 < m; ++s) {
    tour.order.push_back(dummy_next ? cycle[(at + m - s) % m] : cycle[(at + s) % m]);
  }
  tour.cost = internal::order_cost(costs, tour.order, false);
  return tour;
}

Tour plan_visiting_tour(const Vec3& start, const Path& points, const TourOptions& options,
                        const PointCostFn& cost) {
  require_finite(start, "tour start");
  require_valid_path(points, "tour points");
  options.validate();
  const auto node = [&](std::size_t i) -> const Vec3& { return i == 0 ? start : points[i - 1]; };
  const TourCostMatrix costs(points.size() + 1, [&](std::size_t i, std::size_t j) {
    return cost ? cost(node(i), node(j)) : (node(i) - node(j)).norm();
  });
  Tour tour = solve_open_tour(costs, 0, options);
  tour.order.erase(tour.order.begin());
  for (auto& i : tour.order) --i;
  return tour;
}

}  // namespace adit::core
