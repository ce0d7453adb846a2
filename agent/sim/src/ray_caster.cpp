#include "adit/sim/ray_caster.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::sim {
namespace internal {
namespace {

// One Embree device for the process (Embree devices are thread-safe and costly to create).
RTCDevice shared_device() {
  static const RTCDevice device = [] {
    RTCDevice d = rtcNewDevice("verbose=0");
    if (d == nullptr) {
      throw std::runtime_error("Embree: rtcNewDevice failed (error " +
                               std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
    }
    return d;
  }();
  return device;
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                          const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a;
  const Eigen::Vector3f ac = c - a;
  const Eigen::Vector3f ap = p - a;
  const float d1 = ab.dot(ap);
  const float d2 = ac.dot(ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp);
  const float d4 = ac.dot(bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp);
  const float d6 = ac.dot(cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const float denom = 1.0f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace
}  // namespace internal

struct RayCaster::Impl {
  RTCScene scene{nullptr};
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
  }

  static bool closest_point(RTCPointQueryFunctionArguments* args) {
    const auto* self = static_cast<const Impl*>(args->userPtr);
    const auto& t = self->triangles[args->primID];
    const Eigen::Vector3f p(args->query->x, args->query->y, args->query->z);
    const Eigen::Vector3f q = internal::closest_point_on_triangle(
        p, self->vertices[t[0]], self->vertices[t[1]], self->vertices[t[2]]);
    const float d = (q - p).norm();
    if (d < args->query->radius) {
      args->query->radius = d;
      return true;
    }
    return false;
  }
};

RayCaster::RayCaster(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  mesh.validate("ray caster mesh");
  const RTCDevice device = internal::shared_device();
  impl_->vertices.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) impl_->vertices.push_back(v.cast<float>());
  impl_->triangles = mesh.triangles;
  impl_->scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         impl_->vertices.size()));
  auto* ib = static_cast<std::uint32_t*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(std::uint32_t), impl_->triangles.size()));
  if (vb == nullptr || ib == nullptr) {
    rtcReleaseGeometry(geometry);
    throw std::runtime_error("Embree: cannot allocate geometry buffers");
  }
  for (std::size_t i = 0; i < impl_->vertices.size(); ++i) {
    std::copy_n(impl_->vertices[i].data(), 3, vb + 3 * i);
  }
  for (std::size_t i = 0; i < impl_->triangles.size(); ++i) {
    std::copy_n(impl_->triangles[i].data(), 3, ib + 3 * i);
  }
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
  if (const RTCError error = rtcGetDeviceError(device); error != RTC_ERROR_NONE) {
    throw std::runtime_error("Embree: scene build failed (error " +
                             std::to_string(static_cast<int>(error)) + ")");
  }
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&& other) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&& other) noexcept = default;

std::size_t RayCaster::triangle_count() const { return impl_->triangles.size(); }

namespace {

// The first intersection of the ray with `scene` within max_range (geomID invalid: none).
RTCRayHit intersect(RTCScene scene, const core::Vec3& origin, const core::Vec3& direction,
                    double max_range) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(max_range);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &context, &rh);
  return rh;
}

}  // namespace

std::optional<double> RayCaster::cast(const core::Vec3& origin, const core::Vec3& direction,
                                      double max_range) const {
  const RTCRayHit rh = intersect(impl_->scene, origin, direction, max_range);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return static_cast<double>(rh.ray.tfar);
}

std::optional<RayCaster::Hit> RayCaster::hit(const core::Vec3& origin, const core::Vec3& direction,
                                             double max_range) const {
  const RTCRayHit rh = intersect(impl_->scene, origin, direction, max_range);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  core::Vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  if (!(n.norm() > 0.0)) return std::nullopt;  // a degenerate triangle
  n.normalize();
  if (n.dot(direction) > 0.0) n = -n;
  return Hit{static_cast<double>(rh.ray.tfar), n};
}

void RayCaster::cast_many(const core::Vec3& origin, std::span<const Eigen::Vector3f> directions,
                          double max_range, std::span<float> ranges) const {
  if (directions.size() != ranges.size()) {
    throw std::invalid_argument("cast_many: " + std::to_string(directions.size()) +
                                " directions but " + std::to_string(ranges.size()) +
                                " ranges; the spans must have the same size");
  }
  constexpr std::size_t kPacket = 16;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const Eigen::Vector3f o = origin.cast<float>();
  const float inf = std::numeric_limits<float>::infinity();
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacket];
  for (std::size_t start = 0; start < directions.size(); start += kPacket) {
    const std::size_t n = std::min(kPacket, directions.size() - start);
    for (std::size_t i = 0; i < kPacket; ++i) {
      const bool live = i < n;
      valid[i] = live ? -1 : 0;
      const Eigen::Vector3f d = live ? directions[start + i] : Eigen::Vector3f::UnitX();
      packet.ray.org_x[i] = o.x();
      packet.ray.org_y[i] = o.y();
      packet.ray.org_z[i] = o.z();
      packet.ray.dir_x[i] = d.x();
      packet.ray.dir_y[i] = d.y();
      packet.ray.dir_z[i] = d.z();
      packet.ray.tnear[i] = 0.0f;
      packet.ray.tfar[i] = static_cast<float>(max_range);
      packet.ray.mask[i] = 0xFFFFFFFFu;
      packet.ray.time[i] = 0.0f;
      packet.ray.flags[i] = 0;
      packet.ray.id[i] = static_cast<unsigned>(i);
      packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->scene, &context, &packet);
    for (std::size_t i = 0; i < n; ++i) {
      ranges[start + i] =
          packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? inf : packet.ray.tfar[i];
    }
  }
}

double RayCaster::distance(const core::Vec3& point, double max_distance) const {
  RTCPointQuery query;
  query.x = static_cast<float>(point.x());
  query.y = static_cast<float>(point.y());
  query.z = static_cast<float>(point.z());
  query.time = 0.0f;
  const auto cap = static_cast<float>(max_distance);
  query.radius = cap;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, &Impl::closest_point, impl_.get());
  // An untouched radius means nothing nearer than the cap (whatever its float rounding).
  return query.radius < cap ? std::min(static_cast<double>(query.radius), max_distance)
                            : max_distance;
}

}  // namespace adit::sim
