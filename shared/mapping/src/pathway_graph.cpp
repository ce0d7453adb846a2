#include "adit/mapping/pathway_graph.hpp"

#include "adit/core/checksum.hpp"

#include "cell_key.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace adit::mapping {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kNoNode = std::numeric_limits<std::uint32_t>::max();
constexpr char kMagic[8] = {'A', 'D', 'I', 'T', 'P', 'G', 'R', '1'};
// 4: the ground model (GroundRule) is part of the build and of the bytes.
constexpr std::uint32_t kFormatVersion = 4;
// Straight anchor connections kept for a ground robot: its nearest visible nodes (on a floor
// they surround it; in 3D every visible node within the radius is kept).
constexpr std::size_t kMaxGroundConnections = 8;

using internal::Block;
using internal::block_key;
using internal::block_of;

// Little-endian byte writer / reader of plain values.
class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > bytes_.size()) {
      throw std::invalid_argument("pathway graph bytes: truncated");
    }
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  [[nodiscard]] bool done() const { return pos_ == bytes_.size(); }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_{0};
};

// Union-find over cell indices.
class Pieces {
 public:
  explicit Pieces(std::size_t n) : parent_(n) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::uint32_t> parent_;
};

double polyline_length(const core::Path& p) { return core::path_length(p); }

}  // namespace

void GraphOptions::validate() const {
  if (!std::isfinite(node_spacing_m) || node_spacing_m < 0.0) {
    throw std::invalid_argument("GraphOptions.node_spacing_m must be finite and >= 0 (0: default)");
  }
  if (!std::isfinite(connection_radius_m) || connection_radius_m < 0.0) {
    throw std::invalid_argument(
        "GraphOptions.connection_radius_m must be finite and >= 0 (0: default)");
  }
}

PathwayGraph::PathwayGraph(const CollisionChecker& checker, GraphOptions options)
    : checker_(&checker), options_(options) {
  options_.validate();
  const double res = checker.resolution();
  if (options_.node_spacing_m == 0.0) {
    options_.node_spacing_m = std::max(2.0 * checker.platform().radius, 2.0 * res);
  }
  // Blocks are whole voxels so that every block holds the same number of candidates.
  options_.node_spacing_m = res * std::max(1.0, std::round(options_.node_spacing_m / res));
  if (options_.connection_radius_m == 0.0) {
    options_.connection_radius_m = 2.9 * options_.node_spacing_m;
  }
  if (options_.connection_radius_m < options_.node_spacing_m) {
    throw std::invalid_argument("GraphOptions.connection_radius_m must be >= node_spacing_m");
  }
}

// Ground positions lie on voxel faces (floor level): a quarter voxel up finds their voxel.
std::uint64_t PathwayGraph::cell_key(const Vec3& p) const {
  const double res = checker_->resolution();
  return block_key(block_of(p + Vec3(0, 0, res / 4), checker_->bounds().min, res));
}

std::uint64_t PathwayGraph::block_key_of(const Vec3& p) const {
  return block_key(block_of(p + Vec3(0, 0, checker_->resolution() / 4), checker_->bounds().min,
                            options_.node_spacing_m));
}

void PathwayGraph::index_cells() {
  const CollisionChecker& checker = *checker_;
  const double res = checker.resolution();
  const bool ground = checker.platform().kind == core::PlatformKind::kGround;
  cells_ = checker.valid_positions();
  cell_index_.clear();
  cell_index_.reserve(cells_.size() * 2);
  for (std::uint32_t i = 0; i < cells_.size(); ++i) cell_index_.emplace(cell_key(cells_[i]), i);
  fine_.assign(cells_.size(), {});
  // Neighbours up to two voxels away (5 x 5 x 5): a free segment may pass a voxel whose centre
  // is not valid (the body is checked where it is, not at voxel centres).
  for (std::uint32_t i = 0; i < cells_.size(); ++i) {
    for (int dz = -2; dz <= 2; ++dz) {
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          if (ground && dx == 0 && dy == 0) continue;
          const auto it = cell_index_.find(cell_key(cells_[i] + res * Vec3(dx, dy, dz)));
          if (it == cell_index_.end() || it->second <= i) continue;
          if (!checker.segment_free(cells_[i], cells_[it->second])) continue;
          const auto len = static_cast<float>((cells_[it->second] - cells_[i]).norm());
          fine_[i].emplace_back(it->second, len);
          fine_[it->second].emplace_back(i, len);
        }
      }
    }
  }
  // Pieces: fine-grid components inside each block.
  Pieces pieces(cells_.size());
  for (std::uint32_t i = 0; i < cells_.size(); ++i) {
    for (const auto& [j, len] : fine_[i]) {
      if (block_key_of(cells_[i]) == block_key_of(cells_[j])) pieces.join(i, j);
    }
  }
  // Each piece's node: a "deep" cell (all neighbours joined) nearest the block centre.
  const std::size_t full = ground ? 24 : 124;
  const double spacing = options_.node_spacing_m;
  const Vec3 origin = checker.bounds().min;
  std::unordered_map<std::uint32_t, std::uint32_t> best;  // piece root -> cell
  const auto score = [&](std::uint32_t c) {
    const Block b = block_of(cells_[c] + Vec3(0, 0, res / 4), origin, spacing);
    const Vec3 centre =
        origin + spacing * (Vec3(static_cast<double>(b[0]), static_cast<double>(b[1]),
                                 static_cast<double>(b[2])) +
                            Vec3::Constant(0.5));
    return std::make_pair(fine_[c].size() >= full ? 0 : 1, (cells_[c] - centre).squaredNorm());
  };
  for (std::uint32_t i = 0; i < cells_.size(); ++i) {
    auto [it, inserted] = best.emplace(pieces.find(i), i);
    if (!inserted && score(i) < score(it->second)) it->second = i;
  }
  node_cell_.clear();
  for (const auto& [root, cell] : best) node_cell_.push_back(cell);
  std::sort(node_cell_.begin(), node_cell_.end());  // deterministic node order
  std::unordered_map<std::uint32_t, std::uint32_t> node_of_root;
  nodes_.clear();
  block_nodes_.clear();
  for (std::uint32_t n = 0; n < node_cell_.size(); ++n) {
    node_of_root.emplace(pieces.find(node_cell_[n]), n);
    nodes_.push_back(cells_[node_cell_[n]]);
    block_nodes_[block_key_of(nodes_.back())].push_back(n);
  }
  cell_node_.resize(cells_.size());
  for (std::uint32_t i = 0; i < cells_.size(); ++i) cell_node_[i] = node_of_root.at(pieces.find(i));
}

std::vector<std::uint32_t> PathwayGraph::fine_route(std::uint32_t from, std::uint32_t to) const {
  // Dijkstra over the fine grid, inside the pieces of `from` and `to`.
  const std::uint32_t na = cell_node_[from];
  const std::uint32_t nb = cell_node_[to];
  std::unordered_map<std::uint32_t, std::pair<double, std::uint32_t>> seen;  // cell -> (d, parent)
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  seen[from] = {0.0, kNoNode};
  queue.emplace(0.0, from);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (u == to) break;
    if (d > seen[u].first) continue;
    for (const auto& [v, len] : fine_[u]) {
      if (cell_node_[v] != na && cell_node_[v] != nb) continue;
      const double nd = d + static_cast<double>(len);
      const auto it = seen.find(v);
      if (it == seen.end() || nd < it->second.first) {
        seen[v] = {nd, u};
        queue.emplace(nd, v);
      }
    }
  }
  std::vector<std::uint32_t> out;
  if (seen.find(to) == seen.end()) return out;
  for (std::uint32_t c = to; c != kNoNode; c = seen[c].second) out.push_back(c);
  std::reverse(out.begin(), out.end());
  return out;
}

PathwayGraph PathwayGraph::build(const CollisionChecker& checker, const GraphOptions& options) {
  PathwayGraph g(checker, options);
  g.index_cells();
  const double spacing = g.options_.node_spacing_m;
  const double radius = g.options_.connection_radius_m;
  const Vec3 origin = checker.bounds().min;
  const double res = checker.resolution();
  const auto reach = static_cast<std::int64_t>(std::ceil(radius / spacing));
  struct Edge {
    std::uint32_t to;
    float length;
    std::uint32_t route;
  };
  std::vector<std::vector<Edge>> adjacency(g.nodes_.size());
  std::unordered_set<std::uint64_t> joined;
  const auto pair_key = [](std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
  };
  for (std::uint32_t i = 0; i < g.nodes_.size(); ++i) {
    const Block b = block_of(g.nodes_[i] + Vec3(0, 0, res / 4), origin, spacing);
    for (std::int64_t dz = -reach; dz <= reach; ++dz) {
      for (std::int64_t dy = -reach; dy <= reach; ++dy) {
        for (std::int64_t dx = -reach; dx <= reach; ++dx) {
          const auto it = g.block_nodes_.find(block_key({b[0] + dx, b[1] + dy, b[2] + dz}));
          if (it == g.block_nodes_.end()) continue;
          for (const std::uint32_t j : it->second) {
            if (j <= i) continue;
            const double len = (g.nodes_[j] - g.nodes_[i]).norm();
            if (len > radius || !checker.segment_free(g.nodes_[i], g.nodes_[j])) continue;
            adjacency[i].push_back({j, static_cast<float>(len), kNoNode});
            adjacency[j].push_back({i, static_cast<float>(len), kNoNode});
            joined.insert(pair_key(i, j));
          }
        }
      }
    }
  }
  // Routed edges where the fine grid joins two nodes no straight edge joins.
  for (std::uint32_t c = 0; c < g.cells_.size(); ++c) {
    for (const auto& [d, len] : g.fine_[c]) {
      const std::uint32_t a = g.cell_node_[c];
      const std::uint32_t b = g.cell_node_[d];
      if (a == b || !joined.insert(pair_key(a, b)).second) continue;
      const std::uint32_t lo = std::min(a, b);
      const std::uint32_t hi = std::max(a, b);
      const std::vector<std::uint32_t> cells = g.fine_route(g.node_cell_[lo], g.node_cell_[hi]);
      if (cells.empty()) continue;  // cannot happen: the pieces are joined through c-d
      core::Path route;
      for (const std::uint32_t k : cells) route.push_back(g.cells_[k]);
      const auto id = static_cast<std::uint32_t>(g.routes_.size());
      const auto length = static_cast<float>(polyline_length(route));
      g.routes_.push_back(std::move(route));
      adjacency[lo].push_back({hi, length, id});
      adjacency[hi].push_back({lo, length, id});
    }
  }
  g.offsets_.assign(1, 0);
  for (auto& edges : adjacency) {
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.to < y.to; });
    for (const Edge& e : edges) {
      g.targets_.push_back(e.to);
      g.lengths_.push_back(e.length);
      g.entry_route_.push_back(e.route);
    }
    g.offsets_.push_back(static_cast<std::uint32_t>(g.targets_.size()));
  }
  g.make_report();
  return g;
}

std::vector<std::uint8_t> PathwayGraph::to_bytes() const {
  Writer w;
  for (const char c : kMagic) w.put(c);
  w.put(kFormatVersion);
  const core::PlatformLimits& pl = checker_->platform();
  w.put(static_cast<std::uint8_t>(pl.kind == core::PlatformKind::kAerial ? 1 : 0));
  w.put(pl.radius);
  w.put(pl.height);
  const GroundRule& gr = checker_->ground_rule();
  w.put(static_cast<std::uint8_t>(gr.scan_support ? 1 : 0));
  w.put(gr.max_gap_m);
  w.put(gr.max_step_m);
  w.put(gr.max_slope_deg);
  w.put(gr.max_floor_thickness_m);
  w.put(gr.max_clutter_height_m);
  w.put(checker_->resolution());
  w.put(checker_->map_checksum());
  w.put(options_.node_spacing_m);
  w.put(options_.connection_radius_m);
  w.put(static_cast<std::uint32_t>(nodes_.size()));
  w.put(static_cast<std::uint32_t>(targets_.size()));
  w.put(static_cast<std::uint32_t>(routes_.size()));
  for (const Vec3& p : nodes_) {
    w.put(p.x());
    w.put(p.y());
    w.put(p.z());
  }
  for (const std::uint32_t o : offsets_) w.put(o);
  for (const std::uint32_t t : targets_) w.put(t);
  for (const float l : lengths_) w.put(l);
  for (const std::uint32_t r : entry_route_) w.put(r);
  for (const core::Path& route : routes_) {
    w.put(static_cast<std::uint32_t>(route.size()));
    for (const Vec3& p : route) {
      w.put(p.x());
      w.put(p.y());
      w.put(p.z());
    }
  }
  w.put(core::checksum64(w.bytes));
  return std::move(w.bytes);
}

PathwayGraph PathwayGraph::from_bytes(std::span<const std::uint8_t> bytes,
                                      const CollisionChecker& checker) {
  if (bytes.size() < sizeof(kMagic) + 8 || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw std::invalid_argument("pathway graph bytes: wrong header (expected 'ADITPGR1')");
  }
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (core::checksum64(bytes.first(bytes.size() - 8)) != stored) {
    throw std::invalid_argument("pathway graph bytes: checksum mismatch (truncated or corrupt)");
  }
  Reader r(bytes.subspan(sizeof(kMagic), bytes.size() - sizeof(kMagic) - 8));
  if (r.get<std::uint32_t>() != kFormatVersion) {
    throw std::invalid_argument("pathway graph bytes: unsupported format version");
  }
  const core::PlatformLimits& pl = checker.platform();
  const bool aerial = r.get<std::uint8_t>() == 1;
  const double radius = r.get<double>();
  const double height = r.get<double>();
  GroundRule gr;
  gr.scan_support = r.get<std::uint8_t>() == 1;
  gr.max_gap_m = r.get<double>();
  gr.max_step_m = r.get<double>();
  gr.max_slope_deg = r.get<double>();
  gr.max_floor_thickness_m = r.get<double>();
  gr.max_clutter_height_m = r.get<double>();
  const GroundRule& own = checker.ground_rule();
  const double res = r.get<double>();
  if (aerial != (pl.kind == core::PlatformKind::kAerial) || radius != pl.radius ||
      height != pl.height || res != checker.resolution() || gr.scan_support != own.scan_support ||
      gr.max_gap_m != own.max_gap_m || gr.max_step_m != own.max_step_m ||
      gr.max_slope_deg != own.max_slope_deg ||
      gr.max_floor_thickness_m != own.max_floor_thickness_m ||
      gr.max_clutter_height_m != own.max_clutter_height_m) {
    throw std::invalid_argument(
        "pathway graph bytes: built for another platform, ground rule or resolution");
  }
  if (r.get<std::uint64_t>() != checker.map_checksum()) {
    throw std::invalid_argument("pathway graph bytes: built for another map version (checksum)");
  }
  GraphOptions options;
  options.node_spacing_m = r.get<double>();
  options.connection_radius_m = r.get<double>();
  PathwayGraph g(checker, options);
  const auto n = r.get<std::uint32_t>();
  const auto m = r.get<std::uint32_t>();
  const auto routes = r.get<std::uint32_t>();
  std::vector<Vec3> nodes(n);
  for (Vec3& p : nodes) {
    p.x() = r.get<double>();
    p.y() = r.get<double>();
    p.z() = r.get<double>();
  }
  g.offsets_.resize(static_cast<std::size_t>(n) + 1);
  for (auto& o : g.offsets_) o = r.get<std::uint32_t>();
  g.targets_.resize(m);
  for (auto& t : g.targets_) t = r.get<std::uint32_t>();
  g.lengths_.resize(m);
  for (auto& l : g.lengths_) l = r.get<float>();
  g.entry_route_.resize(m);
  for (auto& e : g.entry_route_) e = r.get<std::uint32_t>();
  g.routes_.resize(routes);
  for (core::Path& route : g.routes_) {
    route.resize(r.get<std::uint32_t>());
    for (Vec3& p : route) {
      p.x() = r.get<double>();
      p.y() = r.get<double>();
      p.z() = r.get<double>();
    }
  }
  if (!r.done()) throw std::invalid_argument("pathway graph bytes: wrong length");
  if (g.offsets_.front() != 0 || g.offsets_.back() != m ||
      !std::is_sorted(g.offsets_.begin(), g.offsets_.end()) ||
      std::any_of(g.targets_.begin(), g.targets_.end(), [n](std::uint32_t t) { return t >= n; }) ||
      std::any_of(g.entry_route_.begin(), g.entry_route_.end(),
                  [routes](std::uint32_t e) { return e != kNoNode && e >= routes; })) {
    throw std::invalid_argument("pathway graph bytes: inconsistent edge table");
  }
  g.index_cells();
  if (g.nodes_ != nodes) {
    throw std::invalid_argument("pathway graph bytes: nodes do not match the checker's map");
  }
  g.make_report();
  return g;
}

void PathwayGraph::make_report() {
  report_ = GraphReport{};
  report_.positions = cells_.size();
  report_.nodes = nodes_.size();
  report_.edges = edge_count();
  Pieces pieces(nodes_.size());
  for (std::uint32_t u = 0; u < nodes_.size(); ++u) {
    for (std::uint32_t e = offsets_[u]; e < offsets_[u + 1]; ++e) pieces.join(u, targets_[e]);
  }
  std::unordered_map<std::uint32_t, std::size_t> size;
  for (std::uint32_t u = 0; u < nodes_.size(); ++u) ++size[pieces.find(u)];
  report_.pieces = size.size();
  for (const auto& [root, n] : size) report_.largest_piece = std::max(report_.largest_piece, n);
  for (const GhostLayer& l : checker_->ghost_floor_layers()) {
    ++report_.ghost_layers;
    report_.ghost_area_m2 += l.area_m2;
  }
}

std::optional<Anchor> PathwayGraph::anchor(const Vec3& p) const {
  const std::optional<Vec3> at = checker_->snap(p);
  if (!at) return std::nullopt;
  Anchor a;
  a.position = *at;
  const auto add = [&](std::uint32_t node, double cost, core::Path via) {
    const auto it = std::find(a.nodes.begin(), a.nodes.end(), node);
    if (it == a.nodes.end()) {
      a.nodes.push_back(node);
      a.costs.push_back(cost);
      a.via.push_back(std::move(via));
    } else if (const auto k = static_cast<std::size_t>(it - a.nodes.begin()); cost < a.costs[k]) {
      a.costs[k] = cost;
      a.via[k] = std::move(via);
    }
  };
  // Through the fine grid to the node of the piece holding the position's voxel (or a
  // neighbouring voxel it sees).
  const double res = checker_->resolution();
  for (int dz = -1; dz <= 1 && a.nodes.empty(); ++dz) {
    for (int dy = -1; dy <= 1 && a.nodes.empty(); ++dy) {
      for (int dx = -1; dx <= 1 && a.nodes.empty(); ++dx) {
        const auto it = cell_index_.find(cell_key(*at + res * Vec3(dx, dy, dz)));
        if (it == cell_index_.end() || !checker_->segment_free(*at, cells_[it->second])) continue;
        const std::uint32_t node = cell_node_[it->second];
        const std::vector<std::uint32_t> route = fine_route(it->second, node_cell_[node]);
        core::Path via;
        for (const std::uint32_t c : route) via.push_back(cells_[c]);
        via.pop_back();  // the node itself
        core::Path full{*at};
        full.insert(full.end(), via.begin(), via.end());
        full.push_back(nodes_[node]);
        add(node, polyline_length(full), std::move(via));
      }
    }
  }
  // Straight to the nearest nodes it sees within the connection radius (a bounded number:
  // farther ones add little that a near one's edges do not give).
  const std::size_t max_straight = checker_->platform().kind == core::PlatformKind::kGround
                                       ? kMaxGroundConnections
                                       : std::numeric_limits<std::size_t>::max();
  const double radius = options_.connection_radius_m;
  const double spacing = options_.node_spacing_m;
  const auto reach = static_cast<std::int64_t>(std::ceil(radius / spacing));
  const Block b = block_of(*at + Vec3(0, 0, res / 4), checker_->bounds().min, spacing);
  std::vector<std::pair<double, std::uint32_t>> candidates;
  for (std::int64_t dz = -reach; dz <= reach; ++dz) {
    for (std::int64_t dy = -reach; dy <= reach; ++dy) {
      for (std::int64_t dx = -reach; dx <= reach; ++dx) {
        const auto it = block_nodes_.find(block_key({b[0] + dx, b[1] + dy, b[2] + dz}));
        if (it == block_nodes_.end()) continue;
        for (const std::uint32_t node : it->second) {
          const double len = (nodes_[node] - *at).norm();
          if (len <= radius) candidates.emplace_back(len, node);
        }
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::size_t straight = 0;
  for (const auto& [len, node] : candidates) {
    if (straight == max_straight) break;
    if (!checker_->segment_free(*at, nodes_[node])) continue;
    add(node, len, {});
    ++straight;
  }
  if (a.nodes.empty()) return std::nullopt;
  return a;
}

void PathwayGraph::dijkstra(const Anchor& source, std::span<const std::uint32_t> wanted,
                            std::vector<double>& dist,
                            std::vector<std::uint32_t>* parent_entry) const {
  dist.assign(nodes_.size(), kInf);
  if (parent_entry != nullptr) parent_entry->assign(nodes_.size(), kNoNode);
  std::vector<char> done(nodes_.size(), 0);
  std::vector<char> want(nodes_.size(), 0);
  std::size_t remaining = 0;
  for (const std::uint32_t w : wanted) {
    if (want[w] == 0) ++remaining;
    want[w] = 1;
  }
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (std::size_t k = 0; k < source.nodes.size(); ++k) {
    const std::uint32_t s = source.nodes[k];
    if (source.costs[k] < dist[s]) {
      dist[s] = source.costs[k];
      queue.emplace(dist[s], s);
    }
  }
  // Settles nodes in increasing distance; a popped entry larger than the best known is stale.
  while (!queue.empty() && remaining > 0) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (done[u] != 0 || d > dist[u]) continue;
    done[u] = 1;
    if (want[u] != 0) --remaining;
    for (std::uint32_t e = offsets_[u]; e < offsets_[u + 1]; ++e) {
      const std::uint32_t v = targets_[e];
      const double nd = d + static_cast<double>(lengths_[e]);
      if (nd < dist[v]) {
        dist[v] = nd;
        if (parent_entry != nullptr) (*parent_entry)[v] = e;
        queue.emplace(nd, v);
      }
    }
  }
}

std::optional<double> PathwayGraph::direct(const Anchor& a, const Anchor& b) const {
  const double len = (b.position - a.position).norm();
  if (len > options_.connection_radius_m || !checker_->segment_free(a.position, b.position)) {
    return std::nullopt;
  }
  return len;
}

std::vector<std::optional<double>> PathwayGraph::distances_from(
    const Anchor& source, std::span<const std::optional<Anchor>> targets) const {
  std::vector<std::uint32_t> wanted;
  for (const auto& t : targets) {
    if (t) wanted.insert(wanted.end(), t->nodes.begin(), t->nodes.end());
  }
  std::vector<double> dist;
  dijkstra(source, wanted, dist, nullptr);
  std::vector<std::optional<double>> out(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (!targets[i]) continue;
    double best = kInf;
    for (std::size_t k = 0; k < targets[i]->nodes.size(); ++k) {
      best = std::min(best, dist[targets[i]->nodes[k]] + targets[i]->costs[k]);
    }
    if (const auto d = direct(source, *targets[i])) best = std::min(best, *d);
    if (best < kInf) out[i] = best;
  }
  return out;
}

std::vector<std::optional<double>> PathwayGraph::distances_from(
    const Vec3& source, std::span<const Vec3> targets) const {
  const std::optional<Anchor> s = anchor(source);
  if (!s) return std::vector<std::optional<double>>(targets.size());
  std::vector<std::optional<Anchor>> anchors;
  anchors.reserve(targets.size());
  for (const Vec3& t : targets) anchors.push_back(anchor(t));
  return distances_from(*s, anchors);
}

std::vector<std::vector<std::optional<double>>> PathwayGraph::distance_matrix(
    std::span<const Vec3> sources, std::span<const Vec3> targets) const {
  std::vector<std::optional<Anchor>> anchors;
  anchors.reserve(targets.size());
  for (const Vec3& t : targets) anchors.push_back(anchor(t));
  std::vector<std::vector<std::optional<double>>> out;
  out.reserve(sources.size());
  for (const Vec3& s : sources) {
    const std::optional<Anchor> a = anchor(s);
    out.push_back(a ? distances_from(*a, anchors)
                    : std::vector<std::optional<double>>(targets.size()));
  }
  return out;
}

std::optional<core::Path> PathwayGraph::path(const Vec3& a, const Vec3& b) const {
  const std::optional<Anchor> sa = anchor(a);
  const std::optional<Anchor> sb = anchor(b);
  if (!sa || !sb) return std::nullopt;
  std::vector<double> dist;
  std::vector<std::uint32_t> parent;
  dijkstra(*sa, sb->nodes, dist, &parent);
  double best = kInf;
  std::size_t last = 0;
  for (std::size_t k = 0; k < sb->nodes.size(); ++k) {
    const double d = dist[sb->nodes[k]] + sb->costs[k];
    if (d < best) {
      best = d;
      last = k;
    }
  }
  const std::optional<double> straight = direct(*sa, *sb);
  if (straight && *straight <= best) return core::Path{sa->position, sb->position};
  if (best == kInf) return std::nullopt;
  // Backwards from the goal: goal, its connection, then node by node to a source node.
  core::Path out{sb->position};
  out.insert(out.end(), sb->via[last].begin(), sb->via[last].end());
  std::uint32_t v = sb->nodes[last];
  out.push_back(nodes_[v]);
  while (parent[v] != kNoNode) {
    const std::uint32_t e = parent[v];
    const auto u = static_cast<std::uint32_t>(
        std::upper_bound(offsets_.begin(), offsets_.end(), e) - offsets_.begin() - 1);
    if (entry_route_[e] != kNoNode) {
      const core::Path& route = routes_[entry_route_[e]];  // from the lower node id
      // Walking v -> u: interior points from v's end to u's end.
      if (v < u) {
        out.insert(out.end(), route.begin() + 1, route.end() - 1);
      } else {
        out.insert(out.end(), route.rbegin() + 1, route.rend() - 1);
      }
    }
    out.push_back(nodes_[u]);
    v = u;
  }
  const auto k = static_cast<std::size_t>(std::find(sa->nodes.begin(), sa->nodes.end(), v) -
                                          sa->nodes.begin());
  out.insert(out.end(), sa->via[k].rbegin(), sa->via[k].rend());
  out.push_back(sa->position);
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace adit::mapping
