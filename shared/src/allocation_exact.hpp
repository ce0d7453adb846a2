#pragma once

#include "adit/core/allocation.hpp"

#include <cstddef>
#include <optional>
#include <vector>

// The exact allocation solver of `allocate` (private to adit::core).

namespace adit::core::internal {

/// A small allocation problem with dense costs: `m` tasks, `robots` robots; +infinity marks a
/// leg that cannot be travelled (or a task the robot cannot do).
struct ExactProblem {
  std::size_t robots{0};
  std::size_t m{0};
  std::vector<double> entry;     ///< robots x m, robot start to task
  std::vector<double> legs;      ///< robots x m x m, task to task
  std::vector<double> home;      ///< robots x m, task to robot start (zeros for open routes)
  std::vector<double> duration;  ///< m
  std::vector<double> weight;    ///< m, priority_weight x max(priority, 0)
  AllocationObjective objective{AllocationObjective::kMakespan};
};

/// Work units of `solve_exact` for `robots` robots and `m` tasks: robots x (3^m + m^2 x 2^m),
/// saturating (no overflow) for large m.
[[nodiscard]] std::size_t exact_work(std::size_t robots, std::size_t m);

/// An optimal allocation (one task-index route per robot) minimising the route values of
/// `AllocationObjective` over every split of the m tasks and every visiting order; nullopt
/// when no allocation does every task at a finite cost. Needs m <= 20.
[[nodiscard]] std::optional<std::vector<std::vector<std::size_t>>> solve_exact(
    const ExactProblem& p);

}  // namespace adit::core::internal
