// import_map: a file's points (or mesh) read, put in the map's frame and units, cleared of
// detached points and checked against the limits before the map is built
// (shared/mapping/README.md, "Import").

#include "adit/mapping/map_import.hpp"
#include "adit/mapping/registration.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string>

namespace adit::mapping {
namespace {

// A parameter as a person writes it ("3", "2.5").
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

constexpr double kMinScale = 1e-6;
constexpr double kMaxScale = 1e6;

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string metres(double v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 6);
  static_cast<void>(ec);
  return {buf, ptr};
}

Vec3 to_map_frame(const Vec3& p, const ImportOptions& o) {
  const Vec3 s = p * o.scale;
  return o.up == UpAxis::kY ? Vec3(s.x(), -s.z(), s.y()) : s;
}

// Of items spanning [lo(i), hi(i)] along one axis, those in the largest group whose spans,
// in order, leave no empty gap wider than kDetachedGapM: true = kept.
template <typename Lo, typename Hi>
std::vector<char> undetached(std::size_t n, const Lo& lo, const Hi& hi) {
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0U);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return lo(a) < lo(b) || (lo(a) == lo(b) && a < b);
  });
  std::size_t best_begin = 0;
  std::size_t best_end = 0;
  std::size_t begin = 0;
  double reach = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k <= n; ++k) {
    if (k == n || (k > begin && lo(order[k]) > reach + kDetachedGapM)) {
      if (k - begin > best_end - best_begin) {
        best_begin = begin;
        best_end = k;
      }
      begin = k;
      reach = -std::numeric_limits<double>::infinity();
    }
    if (k < n) reach = std::max(reach, hi(order[k]));
  }
  std::vector<char> keep(n, 0);
  for (std::size_t k = best_begin; k < best_end; ++k) keep[order[k]] = 1;
  return keep;
}

// Drops, axis by axis, the items detached from the largest group (undetached); counts them in
// `report` as `what` ("points", "triangles").
template <typename T, typename Lo, typename Hi>
void drop_detached(std::vector<T>& items, const Lo& lo, const Hi& hi, std::string_view what,
                   ImportReport& report) {
  for (int a = 0; a < 3; ++a) {
    if (items.empty()) return;
    const auto keep = undetached(
        items.size(), [&](std::size_t i) { return lo(items[i], a); },
        [&](std::size_t i) { return hi(items[i], a); });
    std::size_t w = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (keep[i] != 0) items[w++] = items[i];
    }
    const std::size_t dropped = items.size() - w;
    items.resize(w);
    if (dropped == 0) continue;
    report.dropped.push_back({std::string(what) +
                                  " detached from the rest by an empty slab wider than " +
                                  metres(kDetachedGapM) + " m along " +
                                  std::string(1, static_cast<char>('x' + a)) + " (kDetachedGapM)",
                              dropped});
  }
}

// Throws when `box` does not fit the map at `resolution_m` (kMaxVoxelsFromOrigin,
// kMaxCloudCells), naming the limit and what to change.
void check_extent(const Box& box, double resolution_m, const ImportOptions& options) {
  const std::string hint = "; check the units (scale " + metres(options.scale) +
                           " m per file unit; mm files: scale mm) or use a coarser resolution";
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor(box.min[a] / resolution_m);
    const double hi = std::floor(box.max[a] / resolution_m);
    if (std::max(std::abs(lo), std::abs(hi)) >= kMaxVoxelsFromOrigin) {
      throw std::invalid_argument(
          "the points reach " + metres(std::abs(lo) > std::abs(hi) ? box.min[a] : box.max[a]) +
          " m along " + std::string(1, static_cast<char>('x' + a)) + ", more than " +
          std::to_string(kMaxVoxelsFromOrigin) + " voxels of " + metres(resolution_m) +
          " m from the origin (kMaxVoxelsFromOrigin)" + hint);
    }
    cells *= hi - lo + 3;  // map_from_points' margin, at least one voxel on each side
  }
  if (cells > static_cast<double>(kMaxCloudCells)) {
    const Vec3 size = box.max - box.min;
    throw std::invalid_argument(
        "the points' box of " + metres(size.x()) + " x " + metres(size.y()) + " x " +
        metres(size.z()) + " m is " + metres(cells) + " voxels of " + metres(resolution_m) +
        " m, more than " + std::to_string(kMaxCloudCells) + " (kMaxCloudCells)" + hint);
  }
}

Box box_of(std::span<const Vec3> points) {
  Box b{points.front(), points.front()};
  for (const Vec3& p : points) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

std::vector<Vec3> cloud_points(std::vector<Vec3> points, double resolution_m,
                               const ImportOptions& options, ImportReport& report) {
  report.points_read = points.size();
  for (Vec3& p : points) p = to_map_frame(p, options);
  drop_detached(
      points, [](const Vec3& p, int a) { return p[a]; }, [](const Vec3& p, int a) { return p[a]; },
      "points", report);
  if (options.remove_outliers) {
    const OutlierFilter filter;
    FilteredPoints kept = remove_statistical_outliers(points, filter);
    if (kept.removed > 0) {
      report.dropped.push_back({"isolated points (mean distance to their " +
                                    std::to_string(filter.neighbours) + " nearest over " +
                                    number(filter.stddev_factor) +
                                    " standard deviations above the cloud's)",
                                kept.removed});
    }
    points = std::move(kept.points);
  }
  const Box box = box_of(points);  // never empty: the largest group has at least one point
  check_extent(box, resolution_m, options);
  report.extent = box;
  report.points_used = points.size();
  return points;
}

// One point (the voxel centre) per voxel of `resolution_m` that the mesh's surface sampled at
// resolution / 2 (sample_surface's spacing) passes through. Samples are merged into voxel keys
// as they are made: memory is bounded by the occupied voxels, not by the samples.
std::vector<Vec3> mesh_voxels(Mesh mesh, double resolution_m, const ImportOptions& options,
                              ImportReport& report) {
  report.points_read = mesh.vertices.size();
  report.triangles_read = mesh.triangles.size();
  for (Vec3& v : mesh.vertices) v = to_map_frame(v, options);
  using Triangle = std::array<std::uint32_t, 3>;
  const auto& vs = mesh.vertices;
  drop_detached(
      mesh.triangles,
      [&](const Triangle& t, int a) {
        return std::min({vs[t[0]][a], vs[t[1]][a], vs[t[2]][a]});
      },
      [&](const Triangle& t, int a) {
        return std::max({vs[t[0]][a], vs[t[1]][a], vs[t[2]][a]});
      },
      "triangles", report);
  Box box{vs[mesh.triangles.front()[0]], vs[mesh.triangles.front()[0]]};
  for (const Triangle& t : mesh.triangles) {
    for (const std::uint32_t i : t) {
      box.min = box.min.cwiseMin(vs[i]);
      box.max = box.max.cwiseMax(vs[i]);
    }
  }
  check_extent(box, resolution_m, options);  // before a single sample is made
  const double spacing = resolution_m / 2;
  const auto steps = [&](const Triangle& t) {
    const double longest = std::max(
        {(vs[t[1]] - vs[t[0]]).norm(), (vs[t[2]] - vs[t[0]]).norm(), (vs[t[2]] - vs[t[1]]).norm()});
    return std::max(1.0, std::ceil(longest / spacing));
  };
  double samples = 0.0;
  for (const Triangle& t : mesh.triangles) {
    const double n = steps(t);
    samples += (n + 1) * (n + 2) / 2;
  }
  if (samples > static_cast<double>(kMaxMeshSamples)) {
    throw std::invalid_argument("the mesh needs " + metres(samples) + " surface samples at " +
                                metres(spacing) + " m, more than " +
                                std::to_string(kMaxMeshSamples) + " (kMaxMeshSamples)" +
                                "; check the units or use a coarser resolution");
  }
  // Keys within +-kMaxVoxelsFromOrigin (check_extent) fit 16 bits each once offset.
  constexpr std::int64_t kOffset = 32'768;
  const auto key_of = [&](const Vec3& p) {
    std::uint64_t k = 0;
    for (int a = 0; a < 3; ++a) {
      const auto v = static_cast<std::int64_t>(std::floor(p[a] / resolution_m)) + kOffset;
      k = (k << 16) | static_cast<std::uint64_t>(std::clamp<std::int64_t>(v, 0, 65'535));
    }
    return k;
  };
  std::vector<std::uint64_t> keys;
  std::size_t compacted = 0;
  const auto compact = [&] {
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    compacted = keys.size();
  };
  for (const Triangle& t : mesh.triangles) {
    const Vec3& a = vs[t[0]];
    const Vec3& b = vs[t[1]];
    const Vec3& c = vs[t[2]];
    const int n = static_cast<int>(steps(t));
    std::uint64_t last = ~std::uint64_t{0};
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const std::uint64_t k = key_of(a + (b - a) * (static_cast<double>(i) / n) +
                                       (c - a) * (static_cast<double>(j) / n));
        if (k != last) keys.push_back(k);  // neighbouring samples mostly share a voxel
        last = k;
      }
    }
    if (keys.size() > 2 * compacted + (1U << 20)) compact();
  }
  compact();
  if (keys.size() > kMaxImportPoints) {
    throw std::invalid_argument("the mesh's surface fills " + std::to_string(keys.size()) +
                                " voxels, more than " + std::to_string(kMaxImportPoints) +
                                " (kMaxImportPoints); use a coarser resolution");
  }
  std::vector<Vec3> out;
  out.reserve(keys.size());
  for (const std::uint64_t k : keys) {
    Vec3 p;
    for (int a = 2; a >= 0; --a) {
      const auto v = static_cast<std::int64_t>((k >> (16 * (2 - a))) & 0xFFFF) - kOffset;
      p[a] = (static_cast<double>(v) + 0.5) * resolution_m;
    }
    out.push_back(p);
  }
  report.extent = box;
  report.points_used = out.size();
  return out;
}

}  // namespace

void ImportOptions::validate() const {
  if (!(scale >= kMinScale && scale <= kMaxScale)) {
    throw std::invalid_argument(
        "ImportOptions.scale must be in [1e-6, 1e6] metres per file unit, "
        "got " +
        metres(scale));
  }
  if (up != UpAxis::kZ && up != UpAxis::kY) {
    throw std::invalid_argument("ImportOptions.up must be z or y");
  }
}

UpAxis parse_up_axis(std::string_view text) {
  const std::string t = lower(text);
  if (t == "z") return UpAxis::kZ;
  if (t == "y") return UpAxis::kY;
  throw std::invalid_argument("up axis '" + std::string(text) +
                              "' is not accepted; accepted: z, y");
}

std::string_view to_string(UpAxis up) { return up == UpAxis::kY ? "y" : "z"; }

double parse_scale(std::string_view text) {
  const std::string t = lower(text);
  if (t == "m") return 1.0;
  if (t == "cm") return 0.01;
  if (t == "mm") return 0.001;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || !(v >= kMinScale && v <= kMaxScale)) {
    throw std::invalid_argument("scale '" + std::string(text) +
                                "' is not accepted; accepted: m, cm, mm or metres per file unit "
                                "in [1e-6, 1e6] (e.g. 0.001)");
  }
  return v;
}

std::size_t ImportReport::dropped_count() const {
  std::size_t n = 0;
  for (const DroppedPoints& d : dropped) n += d.count;
  return n;
}

std::string ImportReport::summary() const {
  if (format == "bt" || format == "ot") return format + ": an OctoMap, read as it is";
  std::string out =
      format + ", up " + std::string(to_string(options.up)) + ", scale " + metres(options.scale) +
      ": " + std::to_string(points_read) +
      (triangles_read > 0 ? " vertices and " + std::to_string(triangles_read) + " triangles read"
                          : " points read");
  for (const DroppedPoints& d : dropped) {
    out += "; " + std::to_string(d.count) + " " + d.reason + " dropped";
  }
  return out + "; " + std::to_string(points_used) + " points used";
}

ImportedMap import_map(const std::filesystem::path& file, double resolution_m,
                       const ImportOptions& options, const FreeSpaceRule& rule) {
  options.validate();
  ImportReport report;
  report.options = options;
  report.format = lower(file.extension().string());
  if (!report.format.empty()) report.format.erase(0, 1);
  const std::string& ext = report.format;
  if (ext == "bt" || ext == "ot") {
    return {OccupancyMap::from_bytes(read_file_bytes(file),
                                     ext == "bt" ? MapFormat::kBt : MapFormat::kOt),
            report};
  }
  if (ext != "pcd" && ext != "ply" && ext != "obj") {
    throw std::invalid_argument("map file '" + file.string() + "': extension '." + ext +
                                "' unknown; accepted: .bt, .ot, .pcd, .ply, .obj");
  }
  static_cast<void>(OccupancyMap(resolution_m));  // validates the resolution before reading
  rule.validate();
  const std::vector<Vec3> points = [&] {  // the file's bytes freed before the map is built
    const std::vector<std::uint8_t> bytes = read_file_bytes(file);
    if (ext == "obj") return mesh_voxels(parse_obj(bytes), resolution_m, options, report);
    return cloud_points(ext == "pcd" ? parse_pcd(bytes) : parse_ply(bytes), resolution_m, options,
                        report);
  }();
  OccupancyMap map = map_from_points(points, resolution_m, rule);
  return {std::move(map), std::move(report)};
}

OccupancyMap import_map(const std::filesystem::path& file, double resolution_m,
                        const FreeSpaceRule& rule) {
  return import_map(file, resolution_m, ImportOptions{}, rule).map;
}

}  // namespace adit::mapping
