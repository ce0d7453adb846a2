#include "adit/mapping/occupancy_map.hpp"

#include "adit/core/checksum.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace adit::mapping {
namespace {

constexpr std::string_view kBtHeader = "# Octomap OcTree binary file";
constexpr std::string_view kOtHeader = "# Octomap OcTree file";

void check_resolution(double res, std::string_view where) {
  if (!std::isfinite(res) || res < OccupancyMap::kMinResolution ||
      res > OccupancyMap::kMaxResolution) {
    throw std::invalid_argument(std::string(where) + ": resolution " + std::to_string(res) +
                                " m is outside the accepted [" +
                                std::to_string(OccupancyMap::kMinResolution) + ", " +
                                std::to_string(OccupancyMap::kMaxResolution) + "] m");
  }
}

// Reads the text header shared by .bt and .ot up to the "data" line and validates it, so that
// a wrong header or an absurd resolution is reported before OctoMap parses anything; the node
// count the header announces.
std::size_t check_header(std::istream& in, std::string_view expected_first, std::string_view what) {
  std::string line;
  if (!std::getline(in, line) || line.compare(0, expected_first.size(), expected_first) != 0) {
    throw std::invalid_argument(std::string(what) +
                                ": wrong header: the first line must start with '" +
                                std::string(expected_first) + "'");
  }
  bool have_res = false;
  bool have_size = false;
  std::size_t nodes = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') continue;
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key == "data") {
      if (!have_res || !have_size) {
        throw std::invalid_argument(std::string(what) + ": header lacks 'res' or 'size'");
      }
      return nodes;
    }
    if (key == "res") {
      double res = 0.0;
      if (!(fields >> res)) throw std::invalid_argument(std::string(what) + ": bad 'res' line");
      check_resolution(res, what);
      have_res = true;
    } else if (key == "size") {
      long long size = 0;
      if (!(fields >> size) || size < 0) {
        throw std::invalid_argument(std::string(what) + ": bad 'size' line");
      }
      nodes = static_cast<std::size_t>(size);
      have_size = true;
    } else if (key == "id") {
      std::string id;
      fields >> id;
      if (expected_first == kOtHeader && id != "OcTree") {
        throw std::invalid_argument(std::string(what) + ": tree type '" + id +
                                    "' is not supported; accepted: OcTree");
      }
    }
  }
  throw std::invalid_argument(std::string(what) + ": truncated header (no 'data' line)");
}

std::string as_string(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// Walks the tree data from `pos` as OctoMap's readers do, without building it, and returns
// the node count (this node included). OctoMap reads on past the end of a truncated stream
// with undefined bytes (and may build a tree of any size from them), so the data is checked
// first. `.bt` (readBinaryNode): two bytes per inner node, two bits per child (01 occupied
// leaf, 10 free leaf, 11 inner node, 00 none). `.ot` (readNodesRecurs): a float value and a
// byte of child bits per node. Throws std::invalid_argument when the data ends inside the
// tree or nests deeper than OctoMap's 16 levels.
std::size_t count_nodes(const std::string& bytes, std::size_t& pos, MapFormat format, int depth,
                        std::string_view what) {
  constexpr int kMaxDepth = 16;
  if (depth > kMaxDepth) {
    throw std::invalid_argument(std::string(what) +
                                ": corrupt tree data (nodes nested deeper than " +
                                std::to_string(kMaxDepth) + " levels)");
  }
  const std::size_t record = format == MapFormat::kBt ? 2 : sizeof(float) + 1;
  if (bytes.size() - pos < record) {
    throw std::invalid_argument(std::string(what) + ": truncated tree data (ends at byte " +
                                std::to_string(bytes.size()) + " inside the tree)");
  }
  std::array<bool, 8> inner{};
  std::size_t nodes = 1;
  if (format == MapFormat::kBt) {
    const unsigned bits = static_cast<unsigned char>(bytes[pos]) |
                          (static_cast<unsigned>(static_cast<unsigned char>(bytes[pos + 1])) << 8U);
    for (unsigned i = 0; i < 8; ++i) {
      const unsigned child = (bits >> (2 * i)) & 3U;
      nodes += child != 0U ? 1 : 0;
      inner[i] = child == 3U;
    }
  } else {
    const auto bits = static_cast<unsigned char>(bytes[pos + sizeof(float)]);
    for (unsigned i = 0; i < 8; ++i) inner[i] = ((bits >> i) & 1U) != 0U;
  }
  pos += record;
  // .bt leaves are counted by their parent's bits; .ot children are nodes of their own.
  for (const bool child : inner) {
    if (!child) continue;
    const std::size_t below = count_nodes(bytes, pos, format, depth + 1, what);
    nodes += format == MapFormat::kBt ? below - 1 : below;
  }
  return nodes;
}

}  // namespace

bool Box::contains(const Vec3& p) const {
  return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
}

std::string_view to_string(MapFormat format) { return format == MapFormat::kBt ? "bt" : "ot"; }

MapFormat map_format_from_string(std::string_view name) {
  if (name == "bt") return MapFormat::kBt;
  if (name == "ot") return MapFormat::kOt;
  throw std::invalid_argument("map format '" + std::string(name) + "' unknown; accepted: bt, ot");
}

OccupancyMap::OccupancyMap(double resolution_m) {
  check_resolution(resolution_m, "map");
  tree_ = std::make_unique<octomap::OcTree>(resolution_m);
}

OccupancyMap::OccupancyMap(std::unique_ptr<octomap::OcTree> tree) : tree_(std::move(tree)) {
  if (!tree_) throw std::invalid_argument("map: tree is null");
  check_resolution(tree_->getResolution(), "map");
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(const OccupancyMap& other)
    : tree_(std::make_unique<octomap::OcTree>(*other.tree_)) {}
OccupancyMap& OccupancyMap::operator=(const OccupancyMap& other) {
  if (this != &other) tree_ = std::make_unique<octomap::OcTree>(*other.tree_);
  return *this;
}
OccupancyMap::OccupancyMap(OccupancyMap&& other) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&& other) noexcept = default;

OccupancyMap OccupancyMap::from_bytes(std::span<const std::uint8_t> bytes, MapFormat format,
                                      std::string_view source) {
  const std::string text = as_string(bytes);
  const std::string what = !source.empty()            ? std::string(source)
                           : format == MapFormat::kBt ? "map (.bt)"
                                                      : "map (.ot)";
  std::size_t nodes = 0;
  {
    std::istringstream header(text);
    nodes = check_header(header, format == MapFormat::kBt ? kBtHeader : kOtHeader, what);
    std::size_t pos = static_cast<std::size_t>(header.tellg());
    if (nodes > 0) {
      const std::size_t found = count_nodes(text, pos, format, 0, what);
      if (found != nodes) {
        throw std::invalid_argument(what + ": corrupt tree data (" + std::to_string(found) +
                                    " nodes, the header says " + std::to_string(nodes) + ")");
      }
    }
  }
  std::istringstream in(text);
  std::unique_ptr<octomap::OcTree> tree;
  if (format == MapFormat::kBt) {
    tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(in) || in.fail()) tree.reset();
  } else {
    std::unique_ptr<octomap::AbstractOcTree> abstract(octomap::AbstractOcTree::read(in));
    if (dynamic_cast<octomap::OcTree*>(abstract.get()) != nullptr && !in.fail()) {
      tree.reset(static_cast<octomap::OcTree*>(abstract.release()));
    }
  }
  if (!tree || tree->size() != nodes) {
    throw std::invalid_argument(what + ": truncated or corrupt tree data (OctoMap read " +
                                std::to_string(tree ? tree->size() : 0) + " of " +
                                std::to_string(nodes) + " nodes)");
  }
  return OccupancyMap(std::move(tree));
}

OccupancyMap OccupancyMap::from_blob(const core::MapBlob& blob) {
  const MapFormat format = map_format_from_string(blob.format);
  if (core::checksum64(blob.bytes) != blob.checksum) {
    throw std::invalid_argument("map blob '" + blob.map_id + "' v" + std::to_string(blob.version) +
                                ": checksum does not match the bytes");
  }
  return from_bytes(blob.bytes, format);
}

std::vector<std::uint8_t> OccupancyMap::to_bytes(MapFormat format) const {
  std::ostringstream out;
  const bool ok = format == MapFormat::kBt ? tree_->writeBinaryConst(out) : tree_->write(out);
  if (!ok) throw std::runtime_error("map: OctoMap failed to serialise the tree");
  const std::string s = out.str();
  return {s.begin(), s.end()};
}

core::MapBlob OccupancyMap::to_blob(const std::string& map_id, std::uint64_t version,
                                    MapFormat format) const {
  if (map_id.empty()) throw std::invalid_argument("map blob: map_id must not be empty");
  core::MapBlob blob;
  blob.map_id = map_id;
  blob.version = version;
  blob.format = std::string(to_string(format));
  blob.bytes = to_bytes(format);
  blob.checksum = core::checksum64(blob.bytes);
  return blob;
}

std::uint64_t OccupancyMap::checksum() const { return core::checksum64(to_bytes(MapFormat::kBt)); }

double OccupancyMap::resolution() const { return tree_->getResolution(); }

std::optional<Box> OccupancyMap::bounds() const {
  if (tree_->size() == 0) return std::nullopt;
  Box box;
  tree_->getMetricMin(box.min.x(), box.min.y(), box.min.z());
  tree_->getMetricMax(box.max.x(), box.max.y(), box.max.z());
  return box;
}

Occupancy OccupancyMap::occupancy(const Vec3& p) const {
  octomap::OcTreeKey key;
  if (!p.allFinite() || !tree_->coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
    return Occupancy::kUnknown;
  }
  const octomap::OcTreeNode* node = tree_->search(key);
  if (node == nullptr) return Occupancy::kUnknown;
  return tree_->isNodeOccupied(node) ? Occupancy::kOccupied : Occupancy::kFree;
}

MapStatistics OccupancyMap::statistics() const {
  MapStatistics s;
  s.tree_nodes = tree_->size();
  s.memory_bytes = tree_->memoryUsage();
  const double res = resolution();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const auto n = static_cast<std::size_t>(std::lround(std::pow(it.getSize() / res, 3)));
    (tree_->isNodeOccupied(*it) ? s.occupied_voxels : s.free_voxels) += n;
  }
  s.occupied_volume_m3 = static_cast<double>(s.occupied_voxels) * res * res * res;
  s.free_volume_m3 = static_cast<double>(s.free_voxels) * res * res * res;
  s.known_bounds = bounds();
  return s;
}

namespace {

octomap::OcTreeKey key_of(const octomap::OcTree& tree, const Vec3& p, std::string_view field) {
  core::require_finite(p, field);
  octomap::OcTreeKey key;
  if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
    throw std::invalid_argument(std::string(field) +
                                ": point is outside the map's key range (+-32768 voxels)");
  }
  return key;
}

// The key of `p` on each axis, clamped into the key range.
octomap::OcTreeKey clamped_key(const octomap::OcTree& tree, const Vec3& p) {
  octomap::OcTreeKey key;
  for (int a = 0; a < 3; ++a) {
    const double k = std::floor(p[a] / tree.getResolution()) + 32768.0;
    key[a] = static_cast<octomap::key_type>(std::clamp(k, 0.0, 65535.0));
  }
  return key;
}

// Inner-node occupancy (max of the children) refreshed under `node` (depth `depth`, lowest key
// `base`) for the subtrees that overlap the key box [lo, hi]: what a lazy update there left
// stale, at the cost of that region rather than of the whole tree.
void update_inner(octomap::OcTree& tree, octomap::OcTreeNode* node, unsigned depth,
                  const std::array<unsigned, 3>& base, const octomap::OcTreeKey& lo,
                  const octomap::OcTreeKey& hi) {
  if (!tree.nodeHasChildren(node)) return;
  const unsigned half = 1U << (tree.getTreeDepth() - depth - 1);  // a child's size, keys
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    std::array<unsigned, 3> child = base;
    bool overlaps = true;
    for (unsigned a = 0; a < 3; ++a) {
      if ((i >> a) & 1U) child[a] += half;
      overlaps = overlaps && child[a] <= hi[a] && lo[a] < child[a] + half;
    }
    if (overlaps) update_inner(tree, tree.getNodeChild(node, i), depth + 1, child, lo, hi);
  }
  node->updateOccupancyChildren();
}

void update_inner(octomap::OcTree& tree, const octomap::OcTreeKey& lo,
                  const octomap::OcTreeKey& hi) {
  if (tree.getRoot() != nullptr) update_inner(tree, tree.getRoot(), 0, {0, 0, 0}, lo, hi);
}

void set_key(octomap::OcTree& tree, const octomap::OcTreeKey& key, Occupancy state) {
  switch (state) {
    case Occupancy::kOccupied: tree.setNodeValue(key, tree.getClampingThresMaxLog(), true); break;
    case Occupancy::kFree: tree.setNodeValue(key, tree.getClampingThresMinLog(), true); break;
    case Occupancy::kUnknown: tree.deleteNode(key); break;
  }
}

}  // namespace

void OccupancyMap::set(const Vec3& p, Occupancy state) {
  const octomap::OcTreeKey key = key_of(*tree_, p, "map.set point");
  set_key(*tree_, key, state);
  update_inner(*tree_, key, key);
}

void OccupancyMap::set_box(const Box& box, Occupancy state) {
  const octomap::OcTreeKey lo = key_of(*tree_, box.min, "map.set_box min");
  const octomap::OcTreeKey hi = key_of(*tree_, box.max, "map.set_box max");
  for (unsigned z = lo[2]; z <= hi[2]; ++z) {
    for (unsigned y = lo[1]; y <= hi[1]; ++y) {
      for (unsigned x = lo[0]; x <= hi[0]; ++x) {
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(x),
                                     static_cast<octomap::key_type>(y),
                                     static_cast<octomap::key_type>(z));
        const octomap::point3d c = tree_->keyToCoord(key);
        if (box.contains(Vec3(c.x(), c.y(), c.z()))) set_key(*tree_, key, state);
      }
    }
  }
  update_inner(*tree_, lo, hi);
}

void OccupancyMap::insert_scan(const Vec3& origin, std::span<const Vec3> points, double max_range_m,
                               std::span<const Vec3> no_returns) {
  core::require_finite(origin, "scan origin");
  if (!std::isfinite(max_range_m) || max_range_m <= 0.0) {
    throw std::invalid_argument("scan max_range_m must be finite and > 0");
  }
  octomap::Pointcloud cloud;
  cloud.reserve(points.size());
  for (const Vec3& p : points) {
    core::require_finite(p, "scan point");
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                    static_cast<float>(p.z()));
  }
  // Beyond max_range OctoMap inserts a ray's free part only.
  for (const Vec3& d : no_returns) {
    core::require_finite(d, "scan no-return direction");
    if (d.norm() < 1e-9) throw std::invalid_argument("scan no-return direction is zero");
    const Vec3 p = origin + (max_range_m + 2.0 * tree_->getResolution()) * d.normalized();
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                    static_cast<float>(p.z()));
  }
  tree_->insertPointCloud(
      cloud,
      octomap::point3d(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                       static_cast<float>(origin.z())),
      max_range_m, true, true);
  // Every ray, capped at max_range_m, stays in the cube of that half-width around the origin.
  const Vec3 reach = Vec3::Constant(max_range_m + tree_->getResolution());
  update_inner(*tree_, clamped_key(*tree_, origin - reach), clamped_key(*tree_, origin + reach));
}

void SensorModel::validate() const {
  const auto require = [](double v, double lo, double hi, const char* name) {
    if (!(v > lo && v < hi)) {
      throw std::invalid_argument(std::string("SensorModel.") + name + " = " + std::to_string(v) +
                                  "; accepted: (" + std::to_string(lo) + ", " + std::to_string(hi) +
                                  ")");
    }
  };
  require(hit, 0.5, 1.0, "hit");
  require(miss, 0.0, 0.5, "miss");
  require(clamp_min, 0.0, 0.5, "clamp_min");
  require(clamp_max, 0.5, 1.0, "clamp_max");
}

int SensorModel::misses_to_clear() const {
  validate();
  // The first count of misses whose sum takes logit(clamp_max) below 0 (OctoMap's occupied
  // test is log-odds >= 0).
  return 1 + static_cast<int>(std::floor(octomap::logodds(clamp_max) / -octomap::logodds(miss)));
}

void OccupancyMap::set_sensor_model(const SensorModel& model) {
  model.validate();
  tree_->setProbHit(model.hit);
  tree_->setProbMiss(model.miss);
  tree_->setClampingThresMin(model.clamp_min);
  tree_->setClampingThresMax(model.clamp_max);
  const float lo = tree_->getClampingThresMinLog();
  const float hi = tree_->getClampingThresMaxLog();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    it->setLogOdds(std::clamp(it->getLogOdds(), lo, hi));
  }
  tree_->updateInnerOccupancy();
}

void OccupancyMap::fill_unknown_from(const OccupancyMap& prior) {
  if (std::abs(prior.resolution() - resolution()) > 1e-9) {
    throw std::invalid_argument("map.fill_unknown_from: prior resolution " +
                                std::to_string(prior.resolution()) + " m differs from " +
                                std::to_string(resolution()) + " m");
  }
  const octomap::OcTree& src = prior.tree();
  const double res = resolution();
  for (auto it = src.begin_leafs(), end = src.end_leafs(); it != end; ++it) {
    const int n = static_cast<int>(std::lround(it.getSize() / res));
    const double half = it.getSize() / 2.0;
    const octomap::point3d c = it.getCoordinate();
    const octomap::OcTreeKey first =
        src.coordToKey(c.x() - half + res / 2, c.y() - half + res / 2, c.z() - half + res / 2);
    const float value = it->getLogOdds();
    for (int dz = 0; dz < n; ++dz) {
      for (int dy = 0; dy < n; ++dy) {
        for (int dx = 0; dx < n; ++dx) {
          const octomap::OcTreeKey key(static_cast<octomap::key_type>(first[0] + dx),
                                       static_cast<octomap::key_type>(first[1] + dy),
                                       static_cast<octomap::key_type>(first[2] + dz));
          if (tree_->search(key) == nullptr) tree_->setNodeValue(key, value, true);
        }
      }
    }
  }
  tree_->updateInnerOccupancy();
}

OccupancyMap coarsened(const OccupancyMap& map, double resolution_m) {
  check_resolution(resolution_m, "coarsened");
  const double fine = map.resolution();
  if (resolution_m <= fine) return map;
  const octomap::OcTree& src = map.tree();
  constexpr int kCentre = 32768;  // OctoMap's key of the voxel whose lowest corner is 0
  // The coarse voxel index (centred on 0, as OctoMap keys) holding fine key k's centre.
  const auto coarse_index = [&](int k) {
    return static_cast<int>(std::floor((k - kCentre + 0.5) * fine / resolution_m));
  };
  // Coarse key (16 bits per axis) -> occupied.
  std::unordered_map<std::uint64_t, bool> cells;
  cells.reserve(src.getNumLeafNodes());
  for (auto it = src.begin_leafs(), end = src.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey lo = it.getIndexKey();
    const int n = static_cast<int>(std::lround(it.getSize() / fine));
    const bool occupied = src.isNodeOccupied(*it);
    std::array<int, 3> first{};
    std::array<int, 3> last{};
    for (int a = 0; a < 3; ++a) {
      first[a] = coarse_index(lo[a]) + kCentre;
      last[a] = coarse_index(lo[a] + n - 1) + kCentre;
    }
    for (int z = first[2]; z <= last[2]; ++z) {
      for (int y = first[1]; y <= last[1]; ++y) {
        for (int x = first[0]; x <= last[0]; ++x) {
          const std::uint64_t key = static_cast<std::uint64_t>(x) |
                                    (static_cast<std::uint64_t>(y) << 16U) |
                                    (static_cast<std::uint64_t>(z) << 32U);
          const auto [cell, inserted] = cells.try_emplace(key, occupied);
          if (!inserted && occupied) cell->second = true;
        }
      }
    }
  }
  auto tree = std::make_unique<octomap::OcTree>(resolution_m);
  tree->setOccupancyThres(src.getOccupancyThres());
  tree->setClampingThresMin(src.getClampingThresMin());
  tree->setClampingThresMax(src.getClampingThresMax());
  for (const auto& [key, occupied] : cells) {
    const octomap::OcTreeKey k(static_cast<octomap::key_type>(key & 0xFFFFU),
                               static_cast<octomap::key_type>((key >> 16U) & 0xFFFFU),
                               static_cast<octomap::key_type>(key >> 32U));
    tree->setNodeValue(
        k, occupied ? tree->getClampingThresMaxLog() : tree->getClampingThresMinLog(), true);
  }
  tree->updateInnerOccupancy();
  tree->prune();
  return OccupancyMap(std::move(tree));
}

}  // namespace adit::mapping
