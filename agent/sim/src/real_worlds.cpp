// Scenarios built from real geometry nobody here made, read from the data folder (never copied
// into the repository): the DARPA SubT cave tiles joined into a tunnel (subt_cave) and a part
// of the Jinchuan mine scan as oriented disc splats (jinchuan).

#include "scenario_parts.hpp"

#include "adit/mapping/map_import.hpp"

#include <nanoflann.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::sim::internal {
namespace {

// SubT cave tiles (maps/subt_cave/*.obj, exported from Blender): Y up, one unit is 0.1 m (the
// open ends' profiles are 4.4 m wide and 2.8 m high; a tile is 26.1 m long). Their open ends
// share one 14-vertex profile, so tiles joined end to end 261.4 units (26.14 m) apart close
// up: that is the tile pitch used here (not 25 m).
constexpr double kCaveUnit = 0.1;        // m per OBJ unit
constexpr double kCaveSurveyZ = 1.5;     // m above the local floor, the survey scanner
constexpr double kCaveResolution = 0.2;  // m, the historical OctoMap
constexpr double kSeamSnap = 0.12;       // m: seam vertices of a joined tile nearer than this meet

TriangleMesh read_cave_tile(const std::filesystem::path& data, const std::string& file) {
  const std::filesystem::path path = data / "maps" / "subt_cave" / file;
  if (!std::filesystem::is_regular_file(path)) {
    throw std::invalid_argument("scenario 'subt_cave' needs the SubT cave tile " + path.string() +
                                " (not found); pass the data folder holding maps/subt_cave/");
  }
  TriangleMesh m = read_obj(path);
  // Y up (x, y, z) to Z up (x, -z, y), metres: a rotation, so the winding stays as it was.
  for (core::Vec3& v : m.vertices) v = kCaveUnit * core::Vec3(v.x(), -v.z(), v.y());
  return m;
}

// `tile` turned by `yaw` about +z and moved by `offset`.
TriangleMesh placed(TriangleMesh tile, double yaw, const core::Vec3& offset) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, core::Vec3::UnitZ()).toRotationMatrix();
  for (core::Vec3& v : tile.vertices) v = r * v + offset;
  return tile;
}

// Appends `tile` to `tunnel`, moving the tile's vertices that lie within kSeamSnap of a
// tunnel vertex on the seam (the plane through `seam` with normal `axis`) onto that vertex,
// so the open ends' profiles (a few cm apart in the tiles) meet.
void join(TriangleMesh& tunnel, TriangleMesh tile, const core::Vec3& seam, const core::Vec3& axis) {
  std::vector<core::Vec3> rim;
  for (const core::Vec3& v : tunnel.vertices) {
    if (std::abs((v - seam).dot(axis)) < kSeamSnap) rim.push_back(v);
  }
  for (core::Vec3& v : tile.vertices) {
    if (std::abs((v - seam).dot(axis)) >= kSeamSnap) continue;
    for (const core::Vec3& r : rim) {
      if ((r - v).norm() < kSeamSnap) {
        v = r;
        break;
      }
    }
  }
  tunnel.append(tile);
}

}  // namespace

// The first surface above (x, y, `below`): the floor where nothing lies under it.
double floor_at(const RayCaster& caster, double x, double y, double below) {
  const auto up = caster.cast(core::Vec3(x, y, below), core::Vec3::UnitZ(), 20.0);
  if (!up) {
    throw std::logic_error("real world: no floor at (" + std::to_string(x) + ", " +
                           std::to_string(y) + ")");
  }
  return below + *up;
}

// An ROI on a real wall: rays cast from the standoff point (`x`, `y`, heights above its floor)
// along `toward` (horizontal, unit) over a `width` x [z0, z1] grid find the wall; the ROI is
// the rectangle on the plane fitted to the hits (least squares), moved along its normal so
// that it passes through the centre ray's hit (the hits' median depth where that ray finds a
// hole), vertical when `vertical`. `offset` moves it
// that much back toward the standoff point (a slab's face).
core::Polygon real_wall_roi(const RayCaster& caster, double x, double y, const core::Vec3& toward,
                            double width, double z0, double z1, bool vertical, double offset,
                            double below) {
  const double floor = floor_at(caster, x, y, below);
  const core::Vec3 side = toward.cross(core::Vec3::UnitZ()).normalized();
  const core::Vec3 origin(x, y, floor);
  std::vector<core::Vec3> hits;
  constexpr int kSteps = 8;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      const core::Vec3 o = origin + (width * (i / double(kSteps) - 0.5)) * side +
                           (z0 + (z1 - z0) * j / double(kSteps)) * core::Vec3::UnitZ();
      if (const auto d = caster.cast(o, toward, 15.0)) hits.push_back(o + *d * toward);
    }
  }
  if (hits.size() < 20) {
    throw std::logic_error("real world: no wall along the ROI's rays at (" + std::to_string(x) +
                           ", " + std::to_string(y) + ")");
  }
  // Depth of the wall: the centre ray's hit, or the median of the hits where it finds a hole.
  const core::Vec3 centre_ray = origin + 0.5 * (z0 + z1) * core::Vec3::UnitZ();
  double depth = 0.0;
  if (const auto centre = caster.cast(centre_ray, toward, 15.0)) {
    depth = *centre;
  } else {
    std::vector<double> d;
    for (const auto& h : hits) d.push_back((h - centre_ray).dot(toward));
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    depth = d[d.size() / 2];
  }
  core::Vec3 normal = -toward;
  if (!vertical) {
    core::Vec3 mean = core::Vec3::Zero();
    for (const auto& h : hits) mean += h / double(hits.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& h : hits) cov += (h - mean) * (h - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    normal = eig.eigenvectors().col(0);
    if (normal.dot(toward) > 0.0) normal = -normal;
  }
  const core::Vec3 on_wall = centre_ray + depth * toward + offset * normal;
  const core::Vec3 u = core::Vec3::UnitZ().cross(normal).normalized();  // along the wall
  const core::Vec3 v = normal.cross(u);                                 // up the wall
  const double h = 0.5 * (z1 - z0);
  const double w = 0.5 * width;
  // Counter-clockwise seen from the drift: the Newell normal points along `normal`.
  return core::Polygon({on_wall - w * u - h * v, on_wall + w * u - h * v, on_wall + w * u + h * v,
                        on_wall - w * u + h * v});
}

namespace {

// A slab of rock against the wall of `roi` (a vertical ROI on the wall): from `thickness` m
// in front of it to 1 m into the rock, floor to `height` above the ROI's bottom.
TriangleMesh slab_against(const core::Polygon& roi, double thickness, double height) {
  const core::Vec3 n = roi.normal();
  const core::Vec3 c = roi.centroid();
  Eigen::AlignedBox3d box;
  for (const auto& p : roi.vertices()) box.extend(p);
  const double half_width = 0.5 * (box.max() - box.min()).head<2>().norm() + 0.5;
  const double bottom = box.min().z() - 1.5;
  const double top = box.min().z() + height;
  const double depth = thickness + 1.0;  // from the face to 1 m into the rock
  const double middle = 0.5 * (thickness - 1.0);
  const core::Vec3 centre(c.x() + middle * n.x(), c.y() + middle * n.y(), 0.5 * (bottom + top));
  return make_oriented_box(centre, core::Vec3(0.5 * depth, half_width, 0.5 * (top - bottom)),
                           std::atan2(n.y(), n.x()));
}

// The Jinchuan scan (maps/jinchuan_mine/21_all_25_all_downsampled.pcd: 41,238 points, ~0.37 m
// apart, z up, metres) within `box`, as a splat mesh: every point a hexagon (6 triangles) in
// the plane fitted to its 12 nearest neighbours (PCA), of radius the distance to its 6th
// neighbour (at least 0.15 m), so neighbouring splats overlap and close the surface (the
// downsampled scan's walls have gaps of a metre between points); points whose 6th neighbour
// is over 0.9 m away are stray returns and get none.
TriangleMesh jinchuan_splats(const std::filesystem::path& data, const Eigen::AlignedBox3d& box,
                             std::vector<core::Vec3>& points) {  // out: the splats' centres
  const std::filesystem::path path =
      data / "maps" / "jinchuan_mine" / "21_all_25_all_downsampled.pcd";
  if (!std::filesystem::is_regular_file(path)) {
    throw std::invalid_argument("scenario 'jinchuan' needs the Jinchuan scan " + path.string() +
                                " (not found); pass the data folder holding maps/jinchuan_mine/");
  }
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  points.clear();
  for (const core::Vec3& p : mapping::parse_pcd(mapping::read_file_bytes(path))) {
    if (box.contains(p)) points.push_back(p);
  }
  constexpr std::size_t kNeighbours = 12;
  if (points.size() <= kNeighbours) {
    throw std::invalid_argument(path.string() + ": fewer than 13 points in the scenario's window");
  }
  Matrix m(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = points[i];
  const nanoflann::KDTreeEigenMatrixAdaptor<Matrix, 3> tree(3, std::cref(m), 10);
  constexpr int kSides = 6;
  constexpr double kMaxSpacing = 0.9;  // m
  TriangleMesh mesh;
  std::vector<core::Vec3> kept;
  std::vector<Eigen::Index> nearest(kNeighbours + 1);
  std::vector<double> d2(kNeighbours + 1);
  for (const core::Vec3& p : points) {
    tree.query(p.data(), kNeighbours + 1, nearest.data(), d2.data());
    const std::size_t n = kNeighbours + 1;  // the point itself first
    core::Vec3 mean = core::Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) mean += m.row(nearest[k]).transpose() / double(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const core::Vec3 d = m.row(nearest[k]).transpose() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const core::Vec3 normal = eig.eigenvectors().col(0);
    const core::Vec3 u = eig.eigenvectors().col(2);
    const core::Vec3 v = normal.cross(u);
    const double spacing = std::sqrt(d2[6]);
    if (spacing > kMaxSpacing) continue;  // a stray return (dust, a person), no surface
    kept.push_back(p);
    const double radius = std::max(spacing, 0.15);
    const auto centre = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(p);
    for (int k = 0; k < kSides; ++k) {
      const double a = 2.0 * std::numbers::pi * k / kSides;
      mesh.vertices.push_back(p + radius * (std::cos(a) * u + std::sin(a) * v));
    }
    for (std::uint32_t k = 0; k < kSides; ++k) {
      mesh.triangles.push_back({centre, centre + 1 + k, centre + 1 + (k + 1) % kSides});
    }
  }
  points = std::move(kept);
  return mesh;
}

}  // namespace

Scenario jinchuan(const std::filesystem::path& data, std::uint64_t seed) {
  // The western part of the scan: a main drift along y ~ 0 (x -16 to 40, floor rising from
  // -3 m to +2 m), a cross drift north at x ~ 18 and one south at x ~ 32.
  const Eigen::AlignedBox3d window(core::Vec3(-16.0, -31.0, -10.0), core::Vec3(40.0, 17.0, 15.0));
  Scenario s;
  s.name = "jinchuan";
  s.description =
      "A part of the Jinchuan mine LiDAR scan (real drifts: a 56 m main drift whose floor rises "
      "5 m, a cross drift north and one south) ray-cast as oriented disc splats (one hexagon per "
      "scan point, normal from PCA of its neighbours); ROIs J-main-north and J-south-east on the "
      "real walls of "
      "the main drift and the south cross drift, ROI J-slab on a 1 m slab the historical map has "
      "against the west "
      "wall of the north cross drift (gone in the true world).";
  s.seed = seed;
  s.map_resolution = kCaveResolution;
  s.sensors = real_camera_effects();
  std::vector<core::Vec3> scan;
  s.truth = jinchuan_splats(data, window, scan);
  const RayCaster caster(s.truth);
  // The floor at (x, y): the first splat below 1.2 m above the lowest scan point within 1 m
  // (the window holds one level; splats of the walls reach under the floor's edges).
  const auto floor = [&](const RayCaster& c, double x, double y) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& p : scan) {
      if (std::hypot(p.x() - x, p.y() - y) < 1.0) lowest = std::min(lowest, p.z());
    }
    if (!std::isfinite(lowest)) {
      throw std::logic_error("jinchuan: no scan point near (" + std::to_string(x) + ", " +
                             std::to_string(y) + ")");
    }
    const auto down = c.cast(core::Vec3(x, y, lowest + 1.2), -core::Vec3::UnitZ(), 3.0);
    return down ? lowest + 1.2 - *down : lowest;  // a hole between the splats: the points' floor
  };
  // real_wall_roi's floor search from below, from under the floor found here.
  const auto below = [&](double x, double y) { return floor(caster, x, y) - 0.05; };
  s.tasks.push_back(
      ground_task("J-main-north", real_wall_roi(caster, 28.0, -0.5, core::Vec3::UnitY(), 3.0, 0.4,
                                                1.4, true, 0.0, below(28.0, -0.5))));
  s.tasks.push_back(
      ground_task("J-south-east", real_wall_roi(caster, 33.5, -15.0, core::Vec3::UnitX(), 3.0, 0.4,
                                                1.6, true, 0.0, below(33.5, -15.0))));
  const core::Polygon wall = real_wall_roi(caster, 19.0, 11.0, -core::Vec3::UnitX(), 3.0, 0.4, 1.6,
                                           true, 0.0, below(19.0, 11.0));
  constexpr double kSlab = 1.0;  // m
  s.historical = s.truth;
  s.historical.append(slab_against(wall, kSlab, 2.5));
  std::vector<core::Vec3> face;
  for (const auto& p : wall.vertices()) face.push_back(p + kSlab * wall.normal());
  s.tasks.push_back(ground_task("J-slab", core::Polygon(face)));
  const RayCaster history(s.historical);
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{-12.0, 1.0},
                                                                   {18.3, 1.0},
                                                                   {18.3, 12.5},
                                                                   {18.3, 1.0},
                                                                   {32.5, -0.5},
                                                                   {32.5, -18.0},
                                                                   {32.5, -0.5},
                                                                   {38.0, -0.5}}) {
    s.survey.emplace_back(x, y, floor(history, x, y) + kCaveSurveyZ);
  }
  const double start_floor = floor(caster, 24.0, 0.0);
  s.robots.push_back(
      ScenarioRobot{"quadruped-1", core::PlatformLimits::quadruped(),
                    core::ViewPose{core::Vec3(24.0, 0.0, start_floor + kStartHeight), 0.0}});
  return s;
}

Scenario subt_cave(const std::filesystem::path& data, std::uint64_t seed) {
  const TriangleMesh straight = read_cave_tile(data, "straight.obj");
  const TriangleMesh corner = read_cave_tile(data, "corner01.obj");
  constexpr double kPitch = 261.4 * kCaveUnit;  // m, end to end
  constexpr double kPi = std::numbers::pi;
  // Tile A along +x (ends at x = -13.07, 13.07), the corner turned by pi (its open ends face
  // -x and -y), tile B along -y below the corner's south end.
  const core::Vec3 corner_at(kPitch, 0.0, 0.0);
  const core::Vec3 b_at(kPitch, -0.5 * (kPitch + 260.6 * kCaveUnit), 0.0);
  TriangleMesh tunnel = straight;
  join(tunnel, placed(corner, kPi, corner_at), core::Vec3(0.5 * kPitch, 0, 0), core::Vec3::UnitX());
  join(tunnel, placed(straight, 0.5 * kPi, b_at), core::Vec3(kPitch, b_at.y() + 0.5 * kPitch, 0),
       core::Vec3::UnitY());

  Scenario s;
  s.name = "subt_cave";
  s.description =
      "The DARPA SubT cave tiles (real meshes: straight + corner + straight, 0.1 m units, Y up "
      "turned Z up) joined into a ~75 m tunnel with rock piles, gravel and sloped floors; ROI "
      "A-north on the real wall of tile A, ROI B-slab on a 1 m rock slab that the historical "
      "map has against a wall of tile B and the true world has not (the face receded 1 m).";
  s.seed = seed;
  s.map_resolution = kCaveResolution;
  s.sensors = real_camera_effects();
  s.truth = tunnel;
  const RayCaster caster(tunnel);
  // A-north: the north wall of tile A's wide middle; B-slab: the same spot of tile B (its
  // local north is world -x).
  s.tasks.push_back(ground_task(
      "A-north", real_wall_roi(caster, -2.0, 2.7, core::Vec3::UnitY(), 3.0, 0.4, 1.6, true)));
  const core::Polygon wall_b = real_wall_roi(caster, b_at.x() - 2.7, b_at.y() - 2.0,
                                             -core::Vec3::UnitX(), 3.0, 0.5, 1.7, true);
  constexpr double kSlab = 1.0;  // m
  s.historical = tunnel;
  s.historical.append(slab_against(wall_b, kSlab, 2.5));
  std::vector<core::Vec3> face;
  for (const auto& p : wall_b.vertices()) face.push_back(p + kSlab * wall_b.normal());
  s.tasks.push_back(ground_task("B-slab", core::Polygon(face)));

  // The survey along the tunnel's walkable middle, 1.5 m above the floor under each vertex.
  const auto b_local = [&](double x, double y) {  // tile B's frame to the world
    return std::pair{b_at.x() - y, b_at.y() + x};
  };
  std::vector<std::pair<double, double>> xy = {{-12.5, 0.5}, {-3.0, 1.5},  {2.0, 1.5},
                                               {6.0, 0.5},   {13.0, 0.0},  {17.1, -2.0},
                                               {21.1, -4.0}, {24.1, -9.0}, {26.1, -12.8}};
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {13.0, 0.0}, {6.0, 0.5}, {2.0, 1.5}, {-3.0, 1.5}, {-12.5, 0.5}}) {
    xy.push_back(b_local(x, y));
  }
  const RayCaster history(s.historical);
  for (const auto& [x, y] : xy) {
    s.survey.emplace_back(x, y, floor_at(history, x, y) + kCaveSurveyZ);
  }
  const double start_floor = floor_at(caster, -11.0, 0.5);
  s.robots.push_back(
      ScenarioRobot{"quadruped-1", core::PlatformLimits::quadruped(),
                    core::ViewPose{core::Vec3(-11.0, 0.5, start_floor + kStartHeight), 0.0}});
  return s;
}

}  // namespace adit::sim::internal
