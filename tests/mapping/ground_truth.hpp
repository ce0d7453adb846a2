#pragma once

// An independent ground truth for a ground robot on a bare point cloud, from the raw points
// only (no voxels, no free-space rule): a 2.5-D grid of floor cells with scan support where the
// body fits, and shortest distances over it. Shared by the mapping tests and benchmarks.

#include "adit/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <queue>
#include <span>
#include <unordered_map>
#include <vector>

namespace adit::mapping::test {

/// The body and floor the truth is built for (metres).
struct TruthBody {
  double cell{0.25};    ///< grid cell edge
  double support{0.5};  ///< a floor point within this distance of the cell centre carries it
  double radius{0.4};   ///< body radius: no point in it between step and height
  double step{0.3};     ///< points up to this over the floor are floor (roughness, steps)
  double height{0.7};   ///< body height over the floor
  double clutter{3.0};  ///< a surface with another within this below it is not floor
  double roof{10.0};    ///< a floor has a roof (some point) between 1.5 m and this over it
  double surface{0.3};  ///< points closer than this vertically form one surface
};

/// Floor cells: (column, floor height); 8-neighbours joined when their floors differ by at most
/// `step`. Dijkstra with 3-D edge lengths.
class GroundTruth {
 public:
  struct Cell {
    int x;
    int y;
    double floor;
  };

  GroundTruth(std::span<const core::Vec3> points, const TruthBody& body = {}) : body_(body) {
    for (const core::Vec3& p : points) columns_[key(ix(p.x()), ix(p.y()))].push_back(p);
    const int reach = static_cast<int>(std::ceil(std::max(body.support, body.radius) / body.cell));
    std::vector<double> zs;
    std::vector<std::uint64_t> candidates;  // every cell with a point within the support
    const int sup = static_cast<int>(std::ceil(body.support / body.cell));
    for (const auto& [k, unused] : columns_) {
      const int cx = static_cast<int>(static_cast<std::int32_t>(k >> 32));
      const int cy = static_cast<int>(static_cast<std::int32_t>(k & 0xffffffffU));
      for (int dy = -sup; dy <= sup; ++dy) {
        for (int dx = -sup; dx <= sup; ++dx) candidates.push_back(key(cx + dx, cy + dy));
      }
    }
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    for (const std::uint64_t k : candidates) {
      const int cx = static_cast<int>(static_cast<std::int32_t>(k >> 32));
      const int cy = static_cast<int>(static_cast<std::int32_t>(k & 0xffffffffU));
      const double x = (cx + 0.5) * body.cell;
      const double y = (cy + 0.5) * body.cell;
      // Surfaces of the support disc, bottom up: runs of z closer than `surface`.
      zs.clear();
      for_near(cx, cy, reach, x, y, body.support,
               [&](const core::Vec3& p) { zs.push_back(p.z()); });
      std::sort(zs.begin(), zs.end());
      double below = -std::numeric_limits<double>::infinity();  // top of the surface under it
      for (std::size_t i = 0; i < zs.size();) {
        std::size_t j = i;
        while (j + 1 < zs.size() && zs[j + 1] - zs[j] < body.surface) ++j;
        const double f = zs[i];
        const double top = zs[j];
        i = j + 1;
        const bool grounded = below < f - body.clutter;
        below = top;
        if (!grounded) continue;
        bool fits = true;
        bool roofed = false;
        for_near(cx, cy, reach, x, y, body.radius, [&](const core::Vec3& p) {
          if (p.z() > f + body.step && p.z() <= f + body.height) fits = false;
        });
        for_near(cx, cy, reach + 4, x, y, body.radius + 1.0, [&](const core::Vec3& p) {
          if (p.z() >= f + 1.5 && p.z() <= f + body.roof) roofed = true;
        });
        if (fits && roofed) {
          index_.emplace(key(cx, cy), std::vector<std::uint32_t>{});
          index_[key(cx, cy)].push_back(static_cast<std::uint32_t>(cells_.size()));
          cells_.push_back({cx, cy, f});
        }
      }
    }
    edges_.resize(cells_.size());
    for (std::uint32_t a = 0; a < cells_.size(); ++a) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const auto it = index_.find(key(cells_[a].x + dx, cells_[a].y + dy));
          if (it == index_.end()) continue;
          for (const std::uint32_t b : it->second) {
            const double dz = cells_[b].floor - cells_[a].floor;
            if (std::abs(dz) > body.step) continue;
            const double h = body.cell * std::hypot(dx, dy);
            edges_[a].emplace_back(b, std::hypot(h, dz));
          }
        }
      }
    }
  }

  [[nodiscard]] const std::vector<Cell>& cells() const { return cells_; }
  [[nodiscard]] const TruthBody& body() const { return body_; }
  /// Floor point of a cell, metres.
  [[nodiscard]] core::Vec3 position(std::uint32_t c) const {
    return {(cells_[c].x + 0.5) * body_.cell, (cells_[c].y + 0.5) * body_.cell, cells_[c].floor};
  }
  /// Connected pieces: label of each cell, labels by decreasing size; sizes.
  [[nodiscard]] std::pair<std::vector<std::uint32_t>, std::vector<std::size_t>> pieces() const {
    constexpr auto kNone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> label(cells_.size(), kNone);
    std::vector<std::size_t> sizes;
    std::vector<std::uint32_t> stack;
    for (std::uint32_t s = 0; s < cells_.size(); ++s) {
      if (label[s] != kNone) continue;
      const auto l = static_cast<std::uint32_t>(sizes.size());
      sizes.push_back(0);
      label[s] = l;
      stack.assign(1, s);
      while (!stack.empty()) {
        const std::uint32_t u = stack.back();
        stack.pop_back();
        ++sizes.back();
        for (const auto& [v, len] : edges_[u]) {
          if (label[v] == kNone) {
            label[v] = l;
            stack.push_back(v);
          }
        }
      }
    }
    std::vector<std::uint32_t> order(sizes.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return sizes[a] > sizes[b]; });
    std::vector<std::uint32_t> rank(sizes.size());
    std::vector<std::size_t> sorted(sizes.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) {
      rank[order[k]] = k;
      sorted[k] = sizes[order[k]];
    }
    for (auto& l : label) l = rank[l];
    return {label, sorted};
  }
  /// Shortest floor distances from cell `s` (infinity: unreachable).
  [[nodiscard]] std::vector<double> distances_from(std::uint32_t s) const {
    std::vector<double> d(cells_.size(), std::numeric_limits<double>::infinity());
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    d[s] = 0;
    q.emplace(0.0, s);
    while (!q.empty()) {
      const auto [du, u] = q.top();
      q.pop();
      if (du > d[u]) continue;
      for (const auto& [v, len] : edges_[u]) {
        if (du + len < d[v]) {
          d[v] = du + len;
          q.emplace(d[v], v);
        }
      }
    }
    return d;
  }
  /// Height of `p` over the lowest scan point within `radius` horizontally and between `depth`
  /// below and `above` over it; nullopt when there is none.
  [[nodiscard]] std::optional<double> height_over_scan(const core::Vec3& p, double radius,
                                                       double depth, double above) const {
    std::optional<double> low;
    const int reach = static_cast<int>(std::ceil(radius / body_.cell));
    for_near(ix(p.x()), ix(p.y()), reach, p.x(), p.y(), radius, [&](const core::Vec3& q) {
      if (q.z() >= p.z() - depth && q.z() <= p.z() + above && (!low || q.z() < *low)) low = q.z();
    });
    if (!low) return std::nullopt;
    return p.z() - *low;
  }

 private:
  [[nodiscard]] int ix(double v) const { return static_cast<int>(std::floor(v / body_.cell)); }
  static std::uint64_t key(int x, int y) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
           static_cast<std::uint32_t>(y);
  }
  template <class F>
  void for_near(int cx, int cy, int reach, double x, double y, double r, F&& f) const {
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        const auto it = columns_.find(key(cx + dx, cy + dy));
        if (it == columns_.end()) continue;
        for (const core::Vec3& p : it->second) {
          if (std::hypot(p.x() - x, p.y() - y) <= r) f(p);
        }
      }
    }
  }

  TruthBody body_;
  std::unordered_map<std::uint64_t, std::vector<core::Vec3>> columns_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> index_;
  std::vector<Cell> cells_;
  std::vector<std::vector<std::pair<std::uint32_t, double>>> edges_;
};

}  // namespace adit::mapping::test
