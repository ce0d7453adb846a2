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
constexpr std::uint32_t kFormatVersion = 1;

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

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_{0};
};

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

PathwayGraph PathwayGraph::build(const CollisionChecker& checker, const GraphOptions& options) {
  PathwayGraph g(checker, options);
  const double spacing = g.options_.node_spacing_m;
  const double res = checker.resolution();
  const Vec3 origin = checker.bounds().min;
  const std::vector<Vec3> cells = checker.valid_positions();

  // A cell is "deep" when its horizontal neighbours (and, aerial, vertical ones) are valid too:
  // such a cell keeps a margin from walls. Each block's node is its deep cell nearest to the
  // block's centre (any cell when none is deep).
  std::unordered_set<std::uint64_t> valid;
  valid.reserve(cells.size() * 2);
  const auto cell_key = [&](const Vec3& p) { return block_key(block_of(p, origin, res)); };
  for (const Vec3& p : cells) valid.insert(cell_key(p));
  const bool aerial = checker.platform().kind == core::PlatformKind::kAerial;
  std::vector<Vec3> steps{Vec3(res, 0, 0), Vec3(-res, 0, 0), Vec3(0, res, 0), Vec3(0, -res, 0)};
  if (aerial) {
    steps.emplace_back(0, 0, res);
    steps.emplace_back(0, 0, -res);
  }
  struct Best {
    std::uint32_t cell;
    bool deep;
    double offset;
  };
  std::unordered_map<std::uint64_t, Best> best;
  for (std::uint32_t i = 0; i < cells.size(); ++i) {
    const Vec3& p = cells[i];
    bool deep = true;
    for (const Vec3& s : steps) {
      // Ground neighbours may sit one voxel up or down.
      bool found = valid.count(cell_key(p + s)) > 0;
      if (!aerial && !found) {
        found = valid.count(cell_key(p + s + Vec3(0, 0, res))) > 0 ||
                valid.count(cell_key(p + s - Vec3(0, 0, res))) > 0;
      }
      deep = deep && found;
    }
    const Block b = block_of(p, origin, spacing);
    const Vec3 centre =
        origin + spacing * (Vec3(static_cast<double>(b[0]), static_cast<double>(b[1]),
                                 static_cast<double>(b[2])) +
                            Vec3::Constant(0.5));
    const Best candidate{i, deep, (p - centre).squaredNorm()};
    auto [it, inserted] = best.emplace(block_key(b), candidate);
    if (!inserted && (deep > it->second.deep ||
                      (deep == it->second.deep && candidate.offset < it->second.offset))) {
      it->second = candidate;
    }
  }
  // Deterministic node order: by cell order.
  std::vector<std::uint32_t> chosen;
  chosen.reserve(best.size());
  for (const auto& [key, b] : best) chosen.push_back(b.cell);
  std::sort(chosen.begin(), chosen.end());
  for (const std::uint32_t c : chosen) g.nodes_.push_back(cells[c]);
  g.index_blocks();

  const double radius = g.options_.connection_radius_m;
  const auto reach = static_cast<std::int64_t>(std::ceil(radius / spacing));
  std::vector<std::vector<std::pair<std::uint32_t, float>>> adjacency(g.nodes_.size());
  for (std::uint32_t i = 0; i < g.nodes_.size(); ++i) {
    const Block b = block_of(g.nodes_[i], origin, spacing);
    for (std::int64_t dz = -reach; dz <= reach; ++dz) {
      for (std::int64_t dy = -reach; dy <= reach; ++dy) {
        for (std::int64_t dx = -reach; dx <= reach; ++dx) {
          const auto it = g.block_node_.find(block_key({b[0] + dx, b[1] + dy, b[2] + dz}));
          if (it == g.block_node_.end() || it->second <= i) continue;
          const std::uint32_t j = it->second;
          const double len = (g.nodes_[j] - g.nodes_[i]).norm();
          if (len > radius || !checker.segment_free(g.nodes_[i], g.nodes_[j])) continue;
          adjacency[i].emplace_back(j, static_cast<float>(len));
          adjacency[j].emplace_back(i, static_cast<float>(len));
        }
      }
    }
  }
  g.offsets_.assign(1, 0);
  for (auto& edges : adjacency) {
    std::sort(edges.begin(), edges.end());
    for (const auto& [j, len] : edges) {
      g.targets_.push_back(j);
      g.lengths_.push_back(len);
    }
    g.offsets_.push_back(static_cast<std::uint32_t>(g.targets_.size()));
  }
  return g;
}

void PathwayGraph::index_blocks() {
  block_node_.clear();
  const Vec3 origin = checker_->bounds().min;
  for (std::uint32_t i = 0; i < nodes_.size(); ++i) {
    block_node_.emplace(block_key(block_of(nodes_[i], origin, options_.node_spacing_m)), i);
  }
}

std::vector<std::uint8_t> PathwayGraph::to_bytes() const {
  Writer w;
  for (const char c : kMagic) w.put(c);
  w.put(kFormatVersion);
  const core::PlatformLimits& pl = checker_->platform();
  w.put(static_cast<std::uint8_t>(pl.kind == core::PlatformKind::kAerial ? 1 : 0));
  w.put(pl.radius);
  w.put(pl.height);
  w.put(checker_->resolution());
  w.put(checker_->map_checksum());
  w.put(options_.node_spacing_m);
  w.put(options_.connection_radius_m);
  w.put(static_cast<std::uint32_t>(nodes_.size()));
  w.put(static_cast<std::uint32_t>(targets_.size()));
  for (const Vec3& p : nodes_) {
    w.put(p.x());
    w.put(p.y());
    w.put(p.z());
  }
  for (const std::uint32_t o : offsets_) w.put(o);
  for (const std::uint32_t t : targets_) w.put(t);
  for (const float l : lengths_) w.put(l);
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
  Reader r(bytes.subspan(sizeof(kMagic)));
  if (r.get<std::uint32_t>() != kFormatVersion) {
    throw std::invalid_argument("pathway graph bytes: unsupported format version");
  }
  const core::PlatformLimits& pl = checker.platform();
  const bool aerial = r.get<std::uint8_t>() == 1;
  const double radius = r.get<double>();
  const double height = r.get<double>();
  const double res = r.get<double>();
  if (aerial != (pl.kind == core::PlatformKind::kAerial) || radius != pl.radius ||
      height != pl.height || res != checker.resolution()) {
    throw std::invalid_argument("pathway graph bytes: built for another platform or resolution");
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
  const std::size_t expected =
      sizeof(kMagic) + 4 + 1 + 8 * 4 + 8 * 2 + 4 * 2 + static_cast<std::size_t>(n) * 24 +
      (static_cast<std::size_t>(n) + 1) * 4 + static_cast<std::size_t>(m) * 8 + 8;
  if (bytes.size() != expected) throw std::invalid_argument("pathway graph bytes: wrong length");
  g.nodes_.resize(n);
  for (Vec3& p : g.nodes_) {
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
  if (g.offsets_.front() != 0 || g.offsets_.back() != m ||
      !std::is_sorted(g.offsets_.begin(), g.offsets_.end()) ||
      std::any_of(g.targets_.begin(), g.targets_.end(), [n](std::uint32_t t) { return t >= n; })) {
    throw std::invalid_argument("pathway graph bytes: inconsistent edge table");
  }
  g.index_blocks();
  return g;
}

std::optional<Anchor> PathwayGraph::anchor(const Vec3& p) const {
  const std::optional<Vec3> at = checker_->snap(p);
  if (!at) return std::nullopt;
  Anchor a;
  a.position = *at;
  const Vec3 origin = checker_->bounds().min;
  const double spacing = options_.node_spacing_m;
  const Block b = block_of(*at, origin, spacing);
  // Nodes within the connection radius; when none is visible, within twice that.
  for (const double radius : {options_.connection_radius_m, 2.0 * options_.connection_radius_m}) {
    const auto reach = static_cast<std::int64_t>(std::ceil(radius / spacing));
    for (std::int64_t dz = -reach; dz <= reach; ++dz) {
      for (std::int64_t dy = -reach; dy <= reach; ++dy) {
        for (std::int64_t dx = -reach; dx <= reach; ++dx) {
          const auto it = block_node_.find(block_key({b[0] + dx, b[1] + dy, b[2] + dz}));
          if (it == block_node_.end()) continue;
          const double len = (nodes_[it->second] - *at).norm();
          if (len > radius ||
              std::find(a.nodes.begin(), a.nodes.end(), it->second) != a.nodes.end()) {
            continue;
          }
          if (!checker_->segment_free(*at, nodes_[it->second])) continue;
          a.nodes.push_back(it->second);
          a.costs.push_back(len);
        }
      }
    }
    if (!a.nodes.empty()) return a;
  }
  return std::nullopt;
}

void PathwayGraph::dijkstra(const Anchor& source, std::span<const std::uint32_t> wanted,
                            std::vector<double>& dist, std::vector<std::uint32_t>* parent) const {
  dist.assign(nodes_.size(), kInf);
  if (parent != nullptr) parent->assign(nodes_.size(), kNoNode);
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
  while (!queue.empty() && remaining > 0) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (done[u] != 0) continue;
    done[u] = 1;
    if (want[u] != 0) --remaining;
    for (std::uint32_t e = offsets_[u]; e < offsets_[u + 1]; ++e) {
      const std::uint32_t v = targets_[e];
      const double nd = d + static_cast<double>(lengths_[e]);
      if (nd < dist[v]) {
        dist[v] = nd;
        if (parent != nullptr) (*parent)[v] = u;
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
  std::uint32_t last = kNoNode;
  for (std::size_t k = 0; k < sb->nodes.size(); ++k) {
    const double d = dist[sb->nodes[k]] + sb->costs[k];
    if (d < best) {
      best = d;
      last = sb->nodes[k];
    }
  }
  const std::optional<double> straight = direct(*sa, *sb);
  if (straight && *straight <= best) return core::Path{sa->position, sb->position};
  if (last == kNoNode) return std::nullopt;
  core::Path out{sb->position};
  for (std::uint32_t v = last; v != kNoNode; v = parent[v]) out.push_back(nodes_[v]);
  out.push_back(sa->position);
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace adit::mapping
