#include "adit/mapping/path_planner.hpp"

#include "cell_key.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <queue>
#include <stdexcept>

namespace adit::mapping {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

Vec3 to_vec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1], r->values[2]};
}

void set_state(ob::State* s, const Vec3& p) {
  auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  for (unsigned a = 0; a < 3; ++a) r->values[a] = p[static_cast<Eigen::Index>(a)];
}

// Samples around valid voxels: OMPL's uniform sampler would spend nearly every sample in rock.
class CellSampler : public ob::StateSampler {
 public:
  // Seeded locally, so that a planner's samples do not depend on what other threads draw.
  CellSampler(const ob::StateSpace* space, const std::vector<Vec3>& cells, double res, bool ground,
              std::uint32_t seed)
      : ob::StateSampler(space), cells_(cells), res_(res), ground_(ground) {
    rng_.setLocalSeed(seed);
  }

  void sampleUniform(ob::State* state) override {
    const Vec3& c =
        cells_[static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(cells_.size()) - 1))];
    const double h = res_ / 2;
    set_state(state, c + Vec3(rng_.uniformReal(-h, h), rng_.uniformReal(-h, h),
                              ground_ ? 0.0 : rng_.uniformReal(-h, h)));
    space_->enforceBounds(state);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const Vec3 c = to_vec(near);
    set_state(state,
              c + Vec3(rng_.uniformReal(-distance, distance), rng_.uniformReal(-distance, distance),
                       ground_ ? 0.0 : rng_.uniformReal(-distance, distance)));
    space_->enforceBounds(state);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    const Vec3 c = to_vec(mean);
    set_state(state, c + Vec3(rng_.gaussian(0.0, std_dev), rng_.gaussian(0.0, std_dev),
                              ground_ ? 0.0 : rng_.gaussian(0.0, std_dev)));
    space_->enforceBounds(state);
  }

 private:
  const std::vector<Vec3>& cells_;
  double res_;
  bool ground_;
};

// Motions are exactly CollisionChecker::segment_free, so planning, simplification and later
// re-checks agree.
class SegmentValidator : public ob::MotionValidator {
 public:
  SegmentValidator(const ob::SpaceInformationPtr& si, const CollisionChecker& checker)
      : ob::MotionValidator(si), checker_(checker) {}

  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = checker_.segment_free(to_vec(a), to_vec(b));
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b,
                   std::pair<ob::State*, double>& last_valid) const override {
    const Vec3 pa = to_vec(a);
    const Vec3 pb = to_vec(b);
    const int n = std::max(1, static_cast<int>(std::ceil((pb - pa).norm() / checker_.step())));
    for (int i = 1; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      if (!checker_.segment_free(pa + (pb - pa) * (static_cast<double>(i - 1) / n),
                                 pa + (pb - pa) * t)) {
        const double tv = static_cast<double>(i - 1) / n;
        if (last_valid.first != nullptr) set_state(last_valid.first, pa + (pb - pa) * tv);
        last_valid.second = tv;
        invalid_++;
        return false;
      }
    }
    valid_++;
    return true;
  }

 private:
  const CollisionChecker& checker_;
};

PlanResult failure(PlanStatus status, std::string reason) {
  PlanResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSuccess: return "success";
    case PlanStatus::kStartInCollision: return "start_in_collision";
    case PlanStatus::kGoalInCollision: return "goal_in_collision";
    case PlanStatus::kUnreachable: return "unreachable";
    case PlanStatus::kBudgetExhausted: return "budget_exhausted";
  }
  return "unknown";
}

void PlannerOptions::validate() const {
  if (max_iterations == 0) throw std::invalid_argument("PlannerOptions.max_iterations must be > 0");
  if (std::isnan(time_cap_s) || time_cap_s <= 0.0) {
    throw std::invalid_argument("PlannerOptions.time_cap_s must be > 0 s (or infinity), got " +
                                std::to_string(time_cap_s));
  }
  if (seed == 0) throw std::invalid_argument("PlannerOptions.seed must be > 0");
}

core::Path shorten_path(const core::Path& path, const CollisionChecker& checker) {
  core::require_valid_path(path, "shorten_path path");
  if (path.size() < 3) return path;
  // Points along the path about one voxel apart, with the original vertices among them.
  const double spacing = checker.resolution();
  core::Path dense{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3 d = path[i] - path[i - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / spacing)));
    for (int k = 1; k < n; ++k) dense.push_back(path[i - 1] + d * (static_cast<double>(k) / n));
    dense.push_back(path[i]);
  }
  const auto pass = [&checker](const core::Path& in) {
    core::Path out{in.front()};
    std::size_t i = 0;
    while (i + 1 < in.size()) {
      // The next point is always kept (it is on the path); farther ones while the straight
      // line to them stays free.
      std::size_t j = i + 1;
      while (j + 1 < in.size() && checker.segment_free(in[i], in[j + 1])) ++j;
      out.push_back(in[j]);
      i = j;
    }
    return out;
  };
  return pass(pass(dense));
}

PathPlanner::PathPlanner(const CollisionChecker& checker, PlannerOptions options)
    : checker_(&checker), options_(options) {
  options_.validate();
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  cells_ = checker.valid_positions();
  const double res = checker.resolution();
  const Vec3 origin = checker.bounds().min;
  cell_.reserve(cells_.size() * 2);
  for (std::uint32_t i = 0; i < cells_.size(); ++i) {
    cell_.emplace(internal::block_key(internal::block_of(cells_[i], origin, res)), i);
  }
  // Connected components of the valid voxels (flood fill).
  const bool ground = checker.platform().kind == core::PlatformKind::kGround;
  component_.assign(cells_.size(), kNone);
  std::uint32_t label = 0;
  std::vector<std::uint32_t> stack;
  for (std::uint32_t seed = 0; seed < cells_.size(); ++seed) {
    if (component_[seed] != kNone) continue;
    component_[seed] = label;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t u = stack.back();
      stack.pop_back();
      const internal::Block b = internal::block_of(cells_[u], origin, res);
      // Valid voxels up to two apart: a superset of what any free segment between voxels
      // (the pathway graph's fine grid) joins, so kUnreachable is never claimed wrongly there.
      for (std::int64_t dz = -2; dz <= 2; ++dz) {
        for (std::int64_t dy = -2; dy <= 2; ++dy) {
          for (std::int64_t dx = -2; dx <= 2; ++dx) {
            if (ground && dx == 0 && dy == 0) continue;
            const auto it = cell_.find(internal::block_key({b[0] + dx, b[1] + dy, b[2] + dz}));
            if (it == cell_.end() || component_[it->second] != kNone) continue;
            component_[it->second] = label;
            stack.push_back(it->second);
          }
        }
      }
    }
    ++label;
  }
}

std::optional<std::uint32_t> PathPlanner::component_of(const Vec3& p) const {
  // The voxel of `p` or a neighbour it reaches in a straight line.
  const double res = checker_->resolution();
  const internal::Block b = internal::block_of(p, checker_->bounds().min, res);
  for (std::int64_t dz = -1; dz <= 1; ++dz) {
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = cell_.find(internal::block_key({b[0] + dx, b[1] + dy, b[2] + dz}));
        if (it != cell_.end() && checker_->segment_free(p, cells_[it->second])) {
          return component_[it->second];
        }
      }
    }
  }
  return std::nullopt;
}

PlanResult PathPlanner::plan(const Vec3& start, const Vec3& goal) const {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const std::optional<Vec3> s = checker_->snap(start);
  if (!s)
    return failure(PlanStatus::kStartInCollision, "start is not a valid position for the robot");
  const std::optional<Vec3> g = checker_->snap(goal);
  if (!g)
    return failure(PlanStatus::kGoalInCollision, "goal is not a valid position for the robot");
  if (checker_->segment_free(*s, *g)) {
    PlanResult r;
    r.status = PlanStatus::kSuccess;
    r.path = {*s, *g};
    r.length_m = core::path_length(r.path);
    r.planning_time_s = elapsed();
    return r;
  }
  const auto cs = component_of(*s);
  const auto cg = component_of(*g);
  if (cs && cg && *cs != *cg) {
    PlanResult r = failure(PlanStatus::kUnreachable,
                           "start and goal lie in unconnected parts of the free space");
    r.planning_time_s = elapsed();
    return r;
  }

  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  const Box box = checker_->bounds();
  ob::RealVectorBounds bounds(3);
  for (unsigned a = 0; a < 3; ++a) {
    bounds.setLow(a, box.min[static_cast<Eigen::Index>(a)]);
    bounds.setHigh(a, box.max[static_cast<Eigen::Index>(a)]);
  }
  space->setBounds(bounds);
  const double res = checker_->resolution();
  const bool ground = checker_->platform().kind == core::PlatformKind::kGround;
  const std::uint32_t seed = options_.seed;
  space->setStateSamplerAllocator([this, res, ground, seed](const ob::StateSpace* sp) {
    return std::make_shared<CellSampler>(sp, cells_, res, ground, seed);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const CollisionChecker& checker = *checker_;
  si->setStateValidityChecker(
      [&checker](const ob::State* st) { return checker.is_free(to_vec(st)); });
  si->setMotionValidator(std::make_shared<SegmentValidator>(si, checker));
  // PLATFORM.md: the default 1 % of the extent cuts through thin walls.
  si->setStateValidityCheckingResolution(0.5 * res / space->getMaximumExtent());
  si->setup();

  ob::ScopedState<> from(space);
  ob::ScopedState<> to(space);
  set_state(from.get(), *s);
  set_state(to.get(), *g);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(from, to);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setRange(std::max(20.0 * res, 4.0 * checker.platform().radius));
  planner->setProblemDefinition(pdef);
  planner->setup();
  // Work-bounded: RRT-Connect evaluates the condition once per iteration. The wall-clock cap
  // only guards against a pathological map; hitting it is reported (time_capped).
  std::uint64_t iterations = 0;
  bool time_capped = false;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(std::min(options_.time_cap_s, 1e6)));
  const std::uint64_t max_iterations = options_.max_iterations;
  const ob::PlannerStatus status = planner->solve(ob::PlannerTerminationCondition([&] {
    if (++iterations > max_iterations) return true;
    if (iterations % 64 == 1 && std::chrono::steady_clock::now() >= deadline) time_capped = true;
    return time_capped;
  }));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    PlanResult r = failure(
        PlanStatus::kBudgetExhausted,
        time_capped ? "no exact solution within the " + std::to_string(options_.time_cap_s) +
                          " s safety cap (" + std::to_string(iterations) + " iterations)"
                    : "no exact solution within " + std::to_string(max_iterations) +
                          " iterations (not proven unreachable)");
    r.iterations = std::min(iterations, max_iterations);
    r.time_capped = time_capped;
    r.planning_time_s = elapsed();
    return r;
  }
  auto* geometric = pdef->getSolutionPath()->as<og::PathGeometric>();
  core::Path raw;
  for (std::size_t i = 0; i < geometric->getStateCount(); ++i) {
    raw.push_back(to_vec(geometric->getState(i)));
  }
  PlanResult r;
  r.status = PlanStatus::kSuccess;
  r.path = shorten_path(raw, checker);
  // The shortcuts are checked segments; this is a guard, not an expected case.
  if (checker.first_blocked_segment(r.path)) r.path = std::move(raw);
  r.iterations = std::min(iterations, max_iterations);
  r.length_m = core::path_length(r.path);
  r.planning_time_s = elapsed();
  return r;
}

}  // namespace adit::mapping
