#pragma once

// Synthetic mine maps and a fine-grid ground truth, shared by test_mapping and bench_mapping.

#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/path_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <queue>
#include <unordered_map>
#include <vector>

namespace adit::mapping::test {

/// The free space of a synthetic mine as a union of boxes (metres).
using Openings = std::vector<Box>;

/// True when `p` lies in (or on) one of the boxes.
inline bool inside_any(const Openings& openings, const Vec3& p) {
  for (const Box& b : openings) {
    if (b.contains(p)) return true;
  }
  return false;
}

/// Points on the boundary of the union of `openings`, about `spacing` apart: what a LiDAR
/// survey of those openings would give (no sensor origins).
inline std::vector<Vec3> surface_cloud(const Openings& openings, double spacing) {
  std::vector<Vec3> out;
  const double eps = 1e-3;
  for (const Box& b : openings) {
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3;
      const int v = (axis + 2) % 3;
      const int nu = std::max(1, static_cast<int>(std::ceil((b.max[u] - b.min[u]) / spacing)));
      const int nv = std::max(1, static_cast<int>(std::ceil((b.max[v] - b.min[v]) / spacing)));
      for (const double side : {-1.0, 1.0}) {
        for (int i = 0; i <= nu; ++i) {
          for (int j = 0; j <= nv; ++j) {
            Vec3 p;
            p[axis] = side < 0 ? b.min[axis] : b.max[axis];
            p[u] = b.min[u] + (b.max[u] - b.min[u]) * i / nu;
            p[v] = b.min[v] + (b.max[v] - b.min[v]) * j / nv;
            Vec3 outward = p;
            outward[axis] += side * eps;
            // A face shared with another opening is open, not rock.
            if (!inside_any(openings, outward)) out.push_back(p);
          }
        }
      }
    }
  }
  return out;
}

/// A 30 x 4 x 3 m tunnel along +x from the origin, closed at both ends, cut at x = 15 by a
/// 0.4 m wall with a 1.4 x 2.2 m door near one side (y in [0.2, 1.6]).
inline Openings tunnel_with_door(bool door_open = true) {
  Openings o{Box{Vec3(0.0, -2.0, 0.0), Vec3(14.8, 2.0, 3.0)},
             Box{Vec3(15.2, -2.0, 0.0), Vec3(30.0, 2.0, 3.0)}};
  if (door_open) o.push_back(Box{Vec3(14.8, 0.2, 0.0), Vec3(15.2, 1.6, 2.2)});
  return o;
}

/// A ladder of drifts about `total_m` long: two parallel drifts 40 m apart joined by
/// cross-cuts every 40 m; 5 m wide, 4 m high.
inline Openings drift_network(double total_m) {
  const double gap = 40.0;
  const double width = 5.0;
  const double height = 4.0;
  // 2 L + (L / gap + 1) gap = total  =>  L = (total - gap) / 3.
  const double length = std::max(gap, (total_m - gap) / 3.0);
  Openings o{Box{Vec3(0, 0, 0), Vec3(length, width, height)},
             Box{Vec3(0, gap + width, 0), Vec3(length, gap + 2 * width, height)}};
  for (double x = 0.0; x + width <= length; x += gap) {
    o.push_back(Box{Vec3(x, width, 0), Vec3(x + width, gap + width, height)});
  }
  return o;
}

/// Shortest paths on the fine grid of valid voxels: each voxel joined to every valid voxel
/// within two voxels (5 x 5 x 5 neighbourhood; any-angle error under ~3 %) when the straight
/// segment is free. The ground truth the pathway graph and the planner are measured against.
class FineGrid {
 public:
  explicit FineGrid(const CollisionChecker& checker)
      : res_(checker.resolution()), nodes_(checker.valid_positions()) {
    for (std::size_t i = 0; i < nodes_.size(); ++i) index_.emplace(key(nodes_[i]), i);
    edges_.resize(nodes_.size());
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      for (int dz = -2; dz <= 2; ++dz) {
        for (int dy = -2; dy <= 2; ++dy) {
          for (int dx = -2; dx <= 2; ++dx) {
            const auto it = index_.find(key(nodes_[i] + res_ * Vec3(dx, dy, dz)));
            if (it == index_.end() || it->second <= i) continue;
            const std::size_t j = it->second;
            if (!checker.segment_free(nodes_[i], nodes_[j])) continue;
            const double len = (nodes_[j] - nodes_[i]).norm();
            edges_[i].emplace_back(j, len);
            edges_[j].emplace_back(i, len);
          }
        }
      }
    }
  }

  [[nodiscard]] const std::vector<Vec3>& nodes() const { return nodes_; }
  [[nodiscard]] std::optional<std::size_t> node_at(const Vec3& p) const {
    const auto it = index_.find(key(p));
    return it == index_.end() ? std::nullopt : std::optional<std::size_t>(it->second);
  }
  /// Connected pieces: the piece of each node, pieces numbered by decreasing size (0: the
  /// largest), and the size of each piece.
  struct Pieces {
    std::vector<std::size_t> of_node;
    std::vector<std::size_t> sizes;
  };
  [[nodiscard]] Pieces pieces() const {
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> label(nodes_.size(), kNone);
    std::vector<std::size_t> sizes;
    std::vector<std::size_t> stack;
    for (std::size_t s = 0; s < nodes_.size(); ++s) {
      if (label[s] != kNone) continue;
      label[s] = sizes.size();
      sizes.push_back(0);
      stack.push_back(s);
      while (!stack.empty()) {
        const std::size_t u = stack.back();
        stack.pop_back();
        ++sizes.back();
        for (const auto& [v, len] : edges_[u]) {
          if (label[v] == kNone) {
            label[v] = label[s];
            stack.push_back(v);
          }
        }
      }
    }
    std::vector<std::size_t> order(sizes.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
    std::vector<std::size_t> rank(sizes.size());
    Pieces out;
    for (std::size_t k = 0; k < order.size(); ++k) {
      rank[order[k]] = k;
      out.sizes.push_back(sizes[order[k]]);
    }
    for (const std::size_t l : label) out.of_node.push_back(rank[l]);
    return out;
  }
  /// Number of fine-grid edges at node `i` (0: the body fits there but cannot move).
  [[nodiscard]] std::size_t degree(std::size_t i) const { return edges_[i].size(); }

  /// Dijkstra from node `source`: metres to every node, +inf where unreachable.
  [[nodiscard]] std::vector<double> distances_from(std::size_t source) const {
    std::vector<double> dist(nodes_.size(), std::numeric_limits<double>::infinity());
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    dist[source] = 0.0;
    queue.emplace(0.0, source);
    while (!queue.empty()) {
      const auto [d, u] = queue.top();
      queue.pop();
      if (d > dist[u]) continue;
      for (const auto& [v, len] : edges_[u]) {
        if (d + len < dist[v]) {
          dist[v] = d + len;
          queue.emplace(dist[v], v);
        }
      }
    }
    return dist;
  }

 private:
  [[nodiscard]] std::uint64_t key(const Vec3& p) const {
    // Half-voxel units: voxel centres and voxel faces both land on exact integers.
    const auto c = [&](double v) {
      return static_cast<std::uint64_t>(std::llround(2.0 * v / res_) + (1 << 20));
    };
    return c(p.x()) | (c(p.y()) << 21) | (c(p.z()) << 42);
  }

  double res_;
  std::vector<Vec3> nodes_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  std::vector<std::vector<std::pair<std::size_t, double>>> edges_;
};

}  // namespace adit::mapping::test
