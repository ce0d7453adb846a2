#pragma once

#include "adit/core/alignment.hpp"
#include "adit/mapping/occupancy_map.hpp"

#include <cstddef>
#include <string>
#include <vector>

// Change between two visits of one place (issue 15): surfaces that moved by more than the
// noise, after registration, not a voxel XOR (which lists every wall of a map shifted 0.1 m).
//
// A surface is the set of occupied voxel centres of a map. `after` is brought into the frame of
// `before` with `after_to_before` (a RegistrationResult's transform). Then:
//   - a centre of `after` farther than the tolerance from every centre of `before`, in a place
//     `before` knew as free, is surface that APPEARED there (kBecameOccupied: it moved out,
//     into the opening: a rock fall, a muck pile, equipment);
//   - a centre of `before` farther than the tolerance from every centre of `after`, in a place
//     `after` knows as free, is surface that VANISHED (kBecameFree: it moved back, into the
//     rock: the face advanced, a wall spalled).
// A place the other map does not know (unknown: rock, or not scanned that time) is no change:
// the other visit did not see it. So a partial re-scan reports changes only where it looked.
//
// Tolerance (`ChangeOptions::tolerance_for`): two voxelisations of the same surface put their
// centres within res * sqrt(3) of each other (each centre lies within half a voxel diagonal of
// the surface points it holds), plus 3 sigma of the sensor's range noise:
// res * sqrt(3) + 3 * sensor_sigma_m (1.02 m at 0.5 m and 5 cm noise; 0.50 m at 0.2 m). A
// surface that moved less than that is not told from noise; use a finer resolution for finer
// change. The registration error adds to the noise: refuse changes after a failed registration.
//
// Changed centres are clustered on the voxel grid of `before` (neighbours within
// `cluster_gap_m`). Per region: area = voxels * res^2 (the changed surface, one voxel thick),
// displacement = mean distance from each changed point along its surface normal (PCA of its
// neighbours) to the other map's surface, within `max_displacement_m` (the nearest-point
// distance where no surface lies along the normal), direction = the mean displacement vector
// (from the old surface to the new) normalised, volume = area * displacement (the rock moved).

namespace adit::mapping {

/// Direction of a change (see above).
enum class ChangeKind { kBecameOccupied, kBecameFree };

/// Parameters of `compare_maps`.
struct ChangeOptions {
  double sensor_sigma_m{0.05};      ///< 1-sigma range noise of the scanner, m (>= 0)
  double tolerance_m{0.0};          ///< surface distance still called noise, m; 0: derived
  double cluster_gap_m{0.0};        ///< changed points this close join a region, m; 0: 2 res
  double min_region_area_m2{1.0};   ///< smaller regions are counted but not listed (>= 0)
  double max_displacement_m{10.0};  ///< farthest a surface is searched along its normal, m

  /// The tolerance at voxel edge `resolution_m`: tolerance_m, or when 0
  /// resolution_m * sqrt(3) + 3 * sensor_sigma_m.
  [[nodiscard]] double tolerance_for(double resolution_m) const;
  /// Throws std::invalid_argument naming the first negative or non-finite field.
  void validate() const;
};

/// One connected region of moved surface.
struct ChangedRegion {
  ChangeKind kind{ChangeKind::kBecameOccupied};
  Box box;                       ///< box around the changed voxels, m (frame of `before`)
  std::size_t voxels{0};         ///< changed surface voxels
  double area_m2{0.0};           ///< voxels * res^2
  double volume_m3{0.0};         ///< area * displacement
  double displacement_m{0.0};    ///< mean distance the surface moved, m
  Vec3 direction{Vec3::Zero()};  ///< unit mean displacement, old surface -> new

  /// E.g. "3.1 m^2 moved 1.3 m back, into the rock (towards +x)".
  [[nodiscard]] std::string describe() const;
};

/// What changed between two versions of a map of one place.
struct MapChange {
  std::size_t became_occupied{0};      ///< changed centres of `after` (appeared surface)
  std::size_t became_free{0};          ///< changed centres of `before` (vanished surface)
  double tolerance_m{0.0};             ///< the surface distance tolerance used, m
  std::vector<ChangedRegion> regions;  ///< listed regions, largest area first
};

/// Compares `before` and `after` (moved by `after_to_before` into the frame of `before`) as
/// above. Throws std::invalid_argument when the resolutions differ, on bad options or a
/// non-finite transform. Deterministic; thread-safe.
[[nodiscard]] MapChange compare_maps(const OccupancyMap& before, const OccupancyMap& after,
                                     const core::RigidTransform& after_to_before = {},
                                     const ChangeOptions& options = {});

}  // namespace adit::mapping
