#pragma once

#include "adit/mapping/collision_checker.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace adit::mapping {

/// Build parameters of a pathway graph; 0 picks the default noted.
struct GraphOptions {
  double node_spacing_m{0.0};       ///< block edge per node; default max(2 radius, 2 voxels)
  double connection_radius_m{0.0};  ///< longest edge; default 2.9 node spacings

  /// Throws std::invalid_argument on a negative or non-finite value.
  void validate() const;
};

/// What a graph build found: size, pieces, and the map's ghost floor layers.
struct GraphReport {
  std::size_t positions{0};      ///< valid positions (fine-grid voxels)
  std::size_t nodes{0};          ///< graph nodes
  std::size_t edges{0};          ///< undirected edges
  std::size_t pieces{0};         ///< connected pieces of the graph
  std::size_t largest_piece{0};  ///< nodes of the largest piece
  std::size_t ghost_layers{0};   ///< CollisionChecker::ghost_floor_layers() regions (ground)
  double ghost_area_m2{0.0};     ///< their total area, m^2
};

/// Where a position joins the graph: its straight, collision-free connections to nodes.
struct Anchor {
  Vec3 position{Vec3::Zero()};       ///< the query position after CollisionChecker::snap
  std::vector<std::uint32_t> nodes;  ///< node indices it connects to
  std::vector<double> costs;         ///< length of each connection, metres
  std::vector<core::Path> via;       ///< points between position and node (empty: straight)
};

/// The sparse roadmap of METHOD.md §2: traversable distances for one platform over one map
/// version.
///
/// Fine grid: the valid voxels (CollisionChecker::valid_positions), each joined to the valid
/// voxels up to two voxels away (5 x 5 x 5) by free segments. Nodes: the space
/// is cut into blocks of `node_spacing`; each connected piece of the fine grid inside a block
/// gets one node, at its voxel nearest the block's centre among those with all neighbours
/// joined (a margin from walls), so narrow doors keep a node. Edges: straight free segments
/// between nodes within `connection_radius`, plus, wherever the fine grid joins two nodes that
/// no straight edge joins, a routed edge along the fine grid, so the graph is connected exactly
/// where the fine grid is. A query position joins by straight connections to the nearest
/// nodes (ground: the 8 nearest; aerial: all) it sees within the connection radius and by the fine
/// grid to its own piece's node (two positions that see each other also get their direct segment);
/// distances are exact Dijkstra over that graph. Unreachable is nullopt, never a large number.
///
/// The graph refers to the checker it was built or loaded with: that checker must outlive it.
/// Immutable; thread-safe for queries.
class PathwayGraph {
 public:
  /// Builds over the checker's map and platform; throws std::invalid_argument on bad options.
  [[nodiscard]] static PathwayGraph build(const CollisionChecker& checker,
                                          const GraphOptions& options = {});
  /// Loads `to_bytes()` output; throws std::invalid_argument when the bytes are truncated or
  /// corrupt, or were built for another map checksum or platform than `checker`'s.
  [[nodiscard]] static PathwayGraph from_bytes(std::span<const std::uint8_t> bytes,
                                               const CollisionChecker& checker);
  /// Compact serialisation (nodes, CSR edges, build parameters, map checksum, own checksum).
  [[nodiscard]] std::vector<std::uint8_t> to_bytes() const;

  [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
  /// Undirected edges.
  [[nodiscard]] std::size_t edge_count() const { return targets_.size() / 2; }
  /// Node positions, metres.
  [[nodiscard]] const std::vector<Vec3>& nodes() const { return nodes_; }
  /// What the build found (also on load: recomputed from the checker).
  [[nodiscard]] const GraphReport& report() const { return report_; }
  /// Parameters actually used (defaults resolved).
  [[nodiscard]] const GraphOptions& options() const { return options_; }

  /// Connections of `p` to the graph (`p` first goes through CollisionChecker::snap); nullopt when
  /// `p` is not a valid position or sees no node within twice the connection radius.
  [[nodiscard]] std::optional<Anchor> anchor(const Vec3& p) const;
  /// Traversable distance (m) from `source` to each target (one graph search); nullopt for an
  /// unreachable target or an invalid source/target.
  [[nodiscard]] std::vector<std::optional<double>> distances_from(
      const Vec3& source, std::span<const Vec3> targets) const;
  /// As above with anchors computed once by the caller (nullopt target: unreachable).
  [[nodiscard]] std::vector<std::optional<double>> distances_from(
      const Anchor& source, std::span<const std::optional<Anchor>> targets) const;
  /// Distances from every source to every target: result[s][t]; targets anchored once.
  [[nodiscard]] std::vector<std::vector<std::optional<double>>> distance_matrix(
      std::span<const Vec3> sources, std::span<const Vec3> targets) const;
  /// The shortest path from `a` to `b` (both included) over the graph; nullopt if unreachable.
  [[nodiscard]] std::optional<core::Path> path(const Vec3& a, const Vec3& b) const;

 private:
  PathwayGraph(const CollisionChecker& checker, GraphOptions options);
  void index_cells();
  void make_report();
  [[nodiscard]] std::uint64_t cell_key(const Vec3& p) const;
  [[nodiscard]] std::uint64_t block_key_of(const Vec3& p) const;
  [[nodiscard]] std::vector<std::uint32_t> fine_route(std::uint32_t from, std::uint32_t to) const;
  void dijkstra(const Anchor& source, std::span<const std::uint32_t> wanted,
                std::vector<double>& dist, std::vector<std::uint32_t>* parent_entry) const;
  [[nodiscard]] std::optional<double> direct(const Anchor& a, const Anchor& b) const;

  const CollisionChecker* checker_;
  GraphOptions options_;
  // Fine grid, recomputed from the checker on build and on load.
  std::vector<Vec3> cells_;
  std::unordered_map<std::uint64_t, std::uint32_t> cell_index_;
  std::vector<std::vector<std::pair<std::uint32_t, float>>> fine_;
  std::vector<std::uint32_t> cell_node_;  ///< node of each cell's piece
  std::vector<std::uint32_t> node_cell_;  ///< cell of each node
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> block_nodes_;
  // The graph.
  std::vector<Vec3> nodes_;
  std::vector<std::uint32_t> offsets_;  ///< CSR: edges of node i in [offsets_[i], offsets_[i+1])
  std::vector<std::uint32_t> targets_;
  std::vector<float> lengths_;
  std::vector<std::uint32_t> entry_route_;  ///< per CSR entry: index in routes_, or none
  std::vector<core::Path> routes_;          ///< routed edges, from the lower node id to the higher
  GraphReport report_;
};

}  // namespace adit::mapping
