#pragma once

#include "adit/core/geometry.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

// Visiting order of a set of view poses (METHOD.md §4): simulated annealing over 2-opt and
// or-opt moves with geometric cooling on neighbour lists, polished by 2-opt / or-opt local
// search with don't-look bits and a few double-bridge kicks per node (iterated local search).

namespace adit::core {

/// Travel cost between two nodes of a tour problem, by node index (finite, >= 0, symmetric).
using NodeCostFn = std::function<double(std::size_t from, std::size_t to)>;

/// Travel cost between two positions, e.g. a traversable distance over a map (finite, >= 0,
/// symmetric).
using PointCostFn = std::function<double(const Vec3& from, const Vec3& to)>;

/// Symmetric dense cost matrix of a tour problem (n x n, zero diagonal). Immutable;
/// thread-safe.
class TourCostMatrix {
 public:
  /// Evaluates `cost(i, j)` once for each pair i < j (the cost is taken as symmetric); throws
  /// std::invalid_argument when `n` is 0 or a cost is negative, NaN or infinite.
  TourCostMatrix(std::size_t n, const NodeCostFn& cost);

  /// Euclidean distances between `points`, metres; throws std::invalid_argument when `points`
  /// is empty or holds a non-finite coordinate.
  [[nodiscard]] static TourCostMatrix euclidean(const Path& points);

  /// Number of nodes.
  [[nodiscard]] std::size_t size() const { return n_; }
  /// Cost between nodes `from` and `to` (unchecked indices < size()).
  [[nodiscard]] double operator()(std::size_t from, std::size_t to) const {
    return costs_[from * n_ + to];
  }

 private:
  explicit TourCostMatrix(std::size_t n);

  std::size_t n_;
  std::vector<double> costs_;
};

/// Search budget and seed of the tour solver. The search is bounded by work: `max_iterations`
/// annealing trials on a schedule that follows the trial count alone, then a polish of a fixed
/// number of kicks per node, so the same seed gives the same tour on any machine load. The
/// wall-clock cap is a safety net only (it stops the search early, reported in
/// Tour::time_capped, and only then does the result depend on the load).
struct TourOptions {
  std::uint64_t seed{1};                  ///< random seed of the search
  std::uint64_t max_iterations{500'000};  ///< annealing move trials, > 0
  double time_cap_s{30.0};                ///< wall-clock safety cap, s, > 0 (inf: none)

  /// Throws std::invalid_argument naming the field when a budget is 0, negative or NaN.
  void validate() const;
};

/// A visiting order and its cost.
struct Tour {
  std::vector<std::size_t> order;  ///< node (or point) indices in visiting order
  double cost{0.0};                ///< total travel cost along `order` (closed: with the return)
  std::uint64_t iterations{0};     ///< annealing move trials performed
  bool time_capped{false};         ///< the wall-clock safety cap cut the search short
};

/// Closed tour: a cycle through every node of `costs`, reported starting at node 0; `cost`
/// includes the edge back to node 0. Throws std::invalid_argument on invalid `options`.
[[nodiscard]] Tour solve_closed_tour(const TourCostMatrix& costs, const TourOptions& options = {});

/// Open tour: a path through every node of `costs` that starts at node `start` and ends
/// anywhere. Throws std::invalid_argument when `start` >= size or `options` are invalid.
[[nodiscard]] Tour solve_open_tour(const TourCostMatrix& costs, std::size_t start,
                                   const TourOptions& options = {});

/// Visiting order Z* of `points` for a robot at `start` (METHOD.md §4): an open tour from
/// `start`; `order` indexes `points`, `cost` includes the leg from `start`. `cost` empty means
/// Euclidean distance. Throws std::invalid_argument when `points` is empty, a coordinate is
/// non-finite, a cost is negative or non-finite, or `options` are invalid.
[[nodiscard]] Tour plan_visiting_tour(const Vec3& start, const Path& points,
                                      const TourOptions& options = {},
                                      const PointCostFn& cost = {});

}  // namespace adit::core
