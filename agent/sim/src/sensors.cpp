#include "adit/sim/sensors.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::sim {
namespace internal {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Bounds that keep beams x columns and width x height well inside int.
constexpr int kMaxBeams = 1024;
constexpr int kMaxColumns = 65536;
constexpr int kMaxImageSide = 16384;

void require(bool ok, const std::string& field, const std::string& accepted, double value) {
  if (!ok || !std::isfinite(value)) {
    throw std::invalid_argument(field + " = " + std::to_string(value) + " is out of range; " +
                                accepted);
  }
}

// World-frame unit directions of `body` rotated by `yaw` about +z.
void rotate_by_yaw(const std::vector<Eigen::Vector3f>& body, double yaw,
                   std::vector<Eigen::Vector3f>& world) {
  const auto c = static_cast<float>(std::cos(yaw));
  const auto s = static_cast<float>(std::sin(yaw));
  world.resize(body.size());
  for (std::size_t i = 0; i < body.size(); ++i) {
    const Eigen::Vector3f& d = body[i];
    world[i] = Eigen::Vector3f(c * d.x() - s * d.y(), s * d.x() + c * d.y(), d.z());
  }
}

// Standard normal noise at a few ns a sample (std::normal_distribution costs a log and a
// sqrt per pair and was an eighth of a fleet simulation's time): a table of 4096 standard
// normal values (drawn once with a fixed seed, then standardised to mean 0, deviation 1)
// indexed by a xorshift64* stream seeded from the caller's generator, so a sweep is still
// determined by the robot's seed. Range noise needs its spread, not its far tails: the table
// reaches about 3.5 deviations.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::mt19937_64& rng) : state_(rng() | 1U) {}
  /// One N(0, 1) sample.
  float operator()() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return table()[(state_ * 0x2545F4914F6CDD1DULL) >> (64 - kBits)];
  }

 private:
  static constexpr int kBits = 12;
  using Table = std::array<float, std::size_t{1} << kBits>;
  static const Table& table() {
    static const Table values = [] {
      std::mt19937_64 rng(20261214);
      std::normal_distribution<double> normal;
      std::array<double, std::size_t{1} << kBits> raw{};
      double mean = 0.0;
      for (double& v : raw) mean += (v = normal(rng)) / double(raw.size());
      double variance = 0.0;
      for (const double v : raw) variance += (v - mean) * (v - mean) / double(raw.size());
      Table t{};
      for (std::size_t i = 0; i < t.size(); ++i) {
        t[i] = static_cast<float>((raw[i] - mean) / std::sqrt(variance));
      }
      return t;
    }();
    return values;
  }
  std::uint64_t state_;
};

// Whether the world-fixed cube of edge `patch` holding `p` is dark: a hash of its integer
// coordinates below `fraction` (the same cubes in every image and for every robot).
bool dark(const Eigen::Vector3f& p, double patch, double fraction) {
  auto h = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p.x() / patch))) *
               0x9E3779B97F4A7C15ULL ^
           static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p.y() / patch))) *
               0xC2B2AE3D27D4EB4FULL ^
           static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(p.z() / patch))) *
               0x165667B19E3779F9ULL;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * 0x1.0p-53 < fraction;
}

}  // namespace
}  // namespace internal

void LidarConfig::validate() const {
  using internal::require;
  require(beams >= 1 && beams <= internal::kMaxBeams, "lidar beams", "accepted: [1, 1024]", beams);
  require(columns >= 1 && columns <= internal::kMaxColumns, "lidar columns", "accepted: [1, 65536]",
          columns);
  require(vertical_min_deg >= -90.0 && vertical_min_deg <= 90.0, "lidar vertical_min_deg",
          "accepted: [-90, 90] deg", vertical_min_deg);
  require(vertical_max_deg >= vertical_min_deg && vertical_max_deg <= 90.0,
          "lidar vertical_max_deg", "accepted: [vertical_min_deg, 90] deg", vertical_max_deg);
  require(min_range >= 0.0, "lidar min_range", "accepted: >= 0 m", min_range);
  require(max_range > min_range, "lidar max_range", "accepted: > min_range", max_range);
  require(rate_hz > 0.0, "lidar rate_hz", "accepted: > 0 Hz", rate_hz);
  require(range_noise_std >= 0.0, "lidar range_noise_std", "accepted: >= 0 m", range_noise_std);
  core::require_finite(offset, "lidar offset");
}

void DepthCameraConfig::validate() const {
  using internal::require;
  require(width >= 2 && width <= internal::kMaxImageSide, "camera width", "accepted: [2, 16384] px",
          width);
  require(height >= 2 && height <= internal::kMaxImageSide, "camera height",
          "accepted: [2, 16384] px", height);
  require(hfov_deg > 0.0 && hfov_deg < 180.0, "camera hfov_deg", "accepted: (0, 180) deg",
          hfov_deg);
  require(vfov_deg > 0.0 && vfov_deg < 180.0, "camera vfov_deg", "accepted: (0, 180) deg",
          vfov_deg);
  require(min_range >= 0.0, "camera min_range", "accepted: >= 0 m", min_range);
  require(max_range > min_range, "camera max_range", "accepted: > min_range", max_range);
  require(rate_hz > 0.0, "camera rate_hz", "accepted: > 0 Hz", rate_hz);
  require(depth_noise_std >= 0.0, "camera depth_noise_std", "accepted: >= 0 m", depth_noise_std);
  require(depth_noise_quadratic >= 0.0, "camera depth_noise_quadratic", "accepted: >= 0 1/m",
          depth_noise_quadratic);
  require(grazing_limit_deg > 0.0 && grazing_limit_deg <= 90.0, "camera grazing_limit_deg",
          "accepted: (0, 90] deg", grazing_limit_deg);
  require(dark_fraction >= 0.0 && dark_fraction <= 1.0, "camera dark_fraction", "accepted: [0, 1]",
          dark_fraction);
  require(dark_patch_m > 0.0, "camera dark_patch_m", "accepted: > 0 m", dark_patch_m);
  require(pitch_deg >= -90.0 && pitch_deg <= 90.0, "camera pitch_deg", "accepted: [-90, 90] deg",
          pitch_deg);
}

agent::CameraIntrinsics DepthCameraConfig::intrinsics() const {
  agent::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * hfov_deg * internal::kDegToRad);
  k.fy = 0.5 * height / std::tan(0.5 * vfov_deg * internal::kDegToRad);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  k.min_range = min_range;
  k.max_range = max_range;
  return k;
}

Lidar::Lidar(const LidarConfig& config) : config_(config) {
  config_.validate();
  body_directions_.reserve(static_cast<std::size_t>(config_.beams * config_.columns));
  // Beam by beam (ring order): neighbouring rays differ by one column, so 16-ray packets
  // stay coherent.
  for (int b = 0; b < config_.beams; ++b) {
    const double elevation =
        internal::kDegToRad *
        (config_.beams == 1
             ? 0.5 * (config_.vertical_min_deg + config_.vertical_max_deg)
             : config_.vertical_min_deg +
                   (config_.vertical_max_deg - config_.vertical_min_deg) * b / (config_.beams - 1));
    for (int c = 0; c < config_.columns; ++c) {
      const double azimuth = 2.0 * std::numbers::pi * c / config_.columns;
      body_directions_.emplace_back(static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
                                    static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
                                    static_cast<float>(std::sin(elevation)));
    }
  }
}

agent::PointCloud Lidar::scan(const RayCaster& world, const core::Vec3& position, double yaw,
                              double stamp_s, std::uint64_t sequence, std::mt19937_64& rng) const {
  thread_local std::vector<Eigen::Vector3f> directions;
  thread_local std::vector<float> ranges;
  internal::rotate_by_yaw(body_directions_, yaw, directions);
  ranges.resize(directions.size());
  agent::PointCloud cloud;
  cloud.stamp_s = stamp_s;
  cloud.sequence = sequence;
  cloud.origin = position + Eigen::AngleAxisd(yaw, core::Vec3::UnitZ()) * config_.offset;
  world.cast_many(cloud.origin, directions, config_.max_range, ranges);
  internal::GaussianNoise noise(rng);
  cloud.points.reserve(directions.size());
  cloud.max_range = config_.max_range;
  for (std::size_t i = 0; i < directions.size(); ++i) {
    if (ranges[i] > config_.max_range) cloud.no_returns.push_back(directions[i].cast<double>());
    if (!(ranges[i] >= config_.min_range && ranges[i] <= config_.max_range)) continue;
    double r = ranges[i];
    if (config_.range_noise_std > 0.0) {
      r = std::max(config_.min_range, r + config_.range_noise_std * noise());
    }
    cloud.points.push_back(cloud.origin + r * directions[i].cast<double>());
  }
  return cloud;
}

DepthCamera::DepthCamera(const DepthCameraConfig& config)
    : config_(config), intrinsics_((config.validate(), config.intrinsics())) {
  optical_rays_.reserve(static_cast<std::size_t>(config_.width * config_.height));
  for (int v = 0; v < config_.height; ++v) {
    for (int u = 0; u < config_.width; ++u) {
      optical_rays_.push_back(intrinsics_.ray(u, v).cast<float>());
    }
  }
}

Eigen::Isometry3d DepthCamera::world_from_camera(const core::Vec3& position, double yaw) const {
  // Optical frame (x right, y down, z forward) in the body frame (x forward, y left, z up).
  Eigen::Matrix3d body_from_optical;
  body_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(-config_.pitch_deg * internal::kDegToRad, core::Vec3::UnitY())
          .toRotationMatrix();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = position;
  pose.linear() =
      Eigen::AngleAxisd(yaw, core::Vec3::UnitZ()).toRotationMatrix() * tilt * body_from_optical;
  return pose;
}

agent::DepthImage DepthCamera::render(const RayCaster& world,
                                      const Eigen::Isometry3d& world_from_camera, double stamp_s,
                                      std::uint64_t sequence, std::mt19937_64& rng) const {
  thread_local std::vector<Eigen::Vector3f> directions;
  thread_local std::vector<float> ranges;
  const Eigen::Matrix3f rotation = world_from_camera.linear().cast<float>();
  directions.resize(optical_rays_.size());
  for (std::size_t i = 0; i < optical_rays_.size(); ++i)
    directions[i] = rotation * optical_rays_[i];
  ranges.resize(directions.size());
  world.cast_many(world_from_camera.translation(), directions, config_.max_range, ranges);
  agent::DepthImage image;
  image.stamp_s = stamp_s;
  image.sequence = sequence;
  image.intrinsics = intrinsics_;
  image.world_from_camera = world_from_camera;
  image.depth.assign(optical_rays_.size(), 0.0f);
  const auto valid = [&](std::size_t i) {
    return ranges[i] >= config_.min_range && ranges[i] <= config_.max_range;
  };
  // Holes first, on the exact ranges: grazing incidence (the surface normal from the points of
  // the right and lower neighbours) and dark patches.
  thread_local std::vector<std::uint8_t> hole;
  hole.assign(optical_rays_.size(), 0);
  const bool grazing = config_.grazing_limit_deg < 90.0;
  if (grazing || config_.dark_fraction > 0.0) {
    const auto cos_limit =
        static_cast<float>(std::cos(config_.grazing_limit_deg * internal::kDegToRad));
    const auto w = static_cast<std::size_t>(config_.width);
    const Eigen::Vector3f origin = world_from_camera.translation().cast<float>();
    for (std::size_t i = 0; i < optical_rays_.size(); ++i) {
      if (!valid(i)) continue;
      const Eigen::Vector3f p = ranges[i] * directions[i];
      if (config_.dark_fraction > 0.0 &&
          internal::dark(origin + p, config_.dark_patch_m, config_.dark_fraction)) {
        hole[i] = 1;
        continue;
      }
      if (!grazing) continue;
      const std::size_t u = i % w;
      const std::size_t right = u + 1 < w ? i + 1 : i - 1;
      const std::size_t down = i + w < optical_rays_.size() ? i + w : i - w;
      if (!valid(right) || !valid(down)) continue;
      const Eigen::Vector3f n =
          (ranges[right] * directions[right] - p).cross(ranges[down] * directions[down] - p);
      const float norm = n.norm();
      if (norm > 0.0f && std::abs(n.dot(directions[i])) < cos_limit * norm) hole[i] = 1;
    }
  }
  internal::GaussianNoise noise(rng);
  for (std::size_t i = 0; i < optical_rays_.size(); ++i) {
    if (!valid(i) || hole[i] != 0) continue;
    double z = ranges[i] * optical_rays_[i].z();
    const double sigma = config_.depth_noise_std + config_.depth_noise_quadratic * z * z;
    if (sigma > 0.0) z = std::max(1e-3, z + sigma * noise());
    image.depth[i] = static_cast<float>(z);
  }
  return image;
}

}  // namespace adit::sim
