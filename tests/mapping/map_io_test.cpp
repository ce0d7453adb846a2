// Map model, serialisation and import: round trips of every format and every malformed case.

#include "adit/core/checksum.hpp"
#include "adit/mapping/map_import.hpp"
#include "adit/mapping/occupancy_map.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <malloc.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iostream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>

namespace adit::mapping {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes text(const std::string& s) { return {s.begin(), s.end()}; }

std::vector<Vec3> random_cloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  std::vector<Vec3> out(n);
  for (Vec3& p : out) {
    // Values exactly representable as float, so that they survive a float32 file.
    p = Vec3(static_cast<float>(u(rng)), static_cast<float>(u(rng)), static_cast<float>(u(rng)));
  }
  return out;
}

OccupancyMap small_map() {
  OccupancyMap map(0.1);
  map.set_box(Box{Vec3(0, 0, 0), Vec3(1.0, 0.6, 0.5)}, Occupancy::kFree);
  map.set_box(Box{Vec3(0.3, 0.2, 0.1), Vec3(0.5, 0.4, 0.3)}, Occupancy::kOccupied);
  return map;
}

using adit::test::expect_invalid;

TEST(OccupancyMap, RejectsAbsurdResolution) {
  expect_invalid([] { OccupancyMap m(0.0); }, "resolution");
  expect_invalid([] { OccupancyMap m(100.0); }, "resolution");
  expect_invalid([] { OccupancyMap m(std::numeric_limits<double>::quiet_NaN()); }, "resolution");
}

TEST(OccupancyMap, QueriesBoundsAndStatistics) {
  const OccupancyMap map = small_map();
  EXPECT_DOUBLE_EQ(map.resolution(), 0.1);
  EXPECT_EQ(map.occupancy(Vec3(0.45, 0.35, 0.25)), Occupancy::kOccupied);
  EXPECT_EQ(map.occupancy(Vec3(0.85, 0.05, 0.05)), Occupancy::kFree);
  EXPECT_EQ(map.occupancy(Vec3(5, 5, 5)), Occupancy::kUnknown);
  EXPECT_EQ(map.occupancy(Vec3(std::nan(""), 0, 0)), Occupancy::kUnknown);
  const auto box = map.bounds();
  ASSERT_TRUE(box);
  EXPECT_NEAR(box->min.x(), 0.0, 1e-6);
  EXPECT_NEAR(box->max.x(), 1.0, 1e-6);  // voxel centres 0.05 .. 0.95
  const MapStatistics s = map.statistics();
  // Occupied block: voxel centres {0.35, 0.45} x {0.25, 0.35} x {0.15, 0.25}.
  EXPECT_EQ(s.occupied_voxels, 8U);
  EXPECT_EQ(s.occupied_voxels + s.free_voxels, 10U * 6U * 5U);
  EXPECT_NEAR(s.occupied_volume_m3, 8 * 0.001, 1e-9);
  EXPECT_GT(s.memory_bytes, 0U);
}

TEST(OccupancyMap, ScansAndPriorFill) {
  OccupancyMap current(0.1);
  // One ray along +x from the origin to a wall point 2 m away.
  const std::vector<Vec3> hit{Vec3(2.05, 0.05, 0.05)};
  current.insert_scan(Vec3(0.05, 0.05, 0.05), hit, 10.0);
  EXPECT_TRUE(current.is_occupied(Vec3(2.05, 0.05, 0.05)));
  EXPECT_TRUE(current.is_free(Vec3(1.05, 0.05, 0.05)));
  EXPECT_TRUE(current.is_unknown(Vec3(1.05, 1.05, 0.05)));
  // The historical map knows more: it fills only what the current map has not observed.
  OccupancyMap prior(0.1);
  prior.set_box(Box{Vec3(0, 0, 0), Vec3(3, 2, 0.1)}, Occupancy::kFree);
  prior.set(Vec3(2.05, 0.05, 0.05), Occupancy::kFree);
  current.fill_unknown_from(prior);
  EXPECT_TRUE(current.is_free(Vec3(1.05, 1.05, 0.05)));      // from the prior
  EXPECT_TRUE(current.is_occupied(Vec3(2.05, 0.05, 0.05)));  // the current map wins
  EXPECT_THROW(current.fill_unknown_from(OccupancyMap(0.2)), std::invalid_argument);
  EXPECT_THROW(current.insert_scan(Vec3(0, 0, 0), hit, 0.0), std::invalid_argument);
}

// A prior wall read back from `.bt` (at OctoMap's clamp, 0.971) under the agent's model: the
// rays that now pass through it free it after exactly misses_to_clear() scans; a voxel with a
// return in the same scan is not freed by that scan's other rays; a beam with no return
// frees the space up to the range and marks nothing.
TEST(OccupancyMap, ASensorModelLetsAFewScansOverturnAPriorWall) {
  OccupancyMap prior(0.1);
  prior.set_box(Box{Vec3(1.0, -0.5, 0.0), Vec3(1.1, 0.5, 0.1)}, Occupancy::kOccupied);
  OccupancyMap map = OccupancyMap::from_bytes(prior.to_bytes(MapFormat::kBt), MapFormat::kBt);
  const SensorModel model{0.7, 0.35, 0.12, 0.9};
  EXPECT_EQ(model.misses_to_clear(), 4);  // logit(0.9) = 2.20, logit(0.35) = -0.62
  EXPECT_EQ((SensorModel{}.misses_to_clear()), 9) << "OctoMap's defaults";
  map.set_sensor_model(model);
  const Vec3 origin(0.05, 0.05, 0.05);
  const Vec3 wall(1.05, 0.05, 0.05);  // the prior wall voxel the rays cross
  const Vec3 dust(1.05, 0.25, 0.05);  // a wall voxel with a return of its own in the scan
  const std::vector<Vec3> points{Vec3(3.05, 0.05, 0.05), dust, Vec3(3.05, 0.45, 0.05)};
  for (int scan = 1; scan <= model.misses_to_clear(); ++scan) {
    EXPECT_TRUE(map.is_occupied(wall)) << "before scan " << scan;
    map.insert_scan(origin, points, 10.0);
  }
  EXPECT_TRUE(map.is_free(wall));
  EXPECT_TRUE(map.is_occupied(dust));
  EXPECT_TRUE(map.is_occupied(Vec3(3.05, 0.05, 0.05)));
  const std::vector<Vec3> none;
  const std::vector<Vec3> up{Vec3(0, 0, 2)};  // not unit: normalised
  map.insert_scan(origin, none, 1.0, up);
  EXPECT_TRUE(map.is_free(Vec3(0.05, 0.05, 0.95)));
  EXPECT_TRUE(map.is_unknown(Vec3(0.05, 0.05, 1.25))) << "beyond the range";
  EXPECT_THROW(map.insert_scan(origin, none, 1.0, std::vector<Vec3>{Vec3::Zero()}),
               std::invalid_argument);
  EXPECT_THROW(map.set_sensor_model({0.4, 0.35, 0.12, 0.9}), std::invalid_argument);
  EXPECT_THROW(map.set_sensor_model({0.7, 0.6, 0.12, 0.9}), std::invalid_argument);
}

// Edits refresh inner nodes only where they changed: the tree must equal one whose inner nodes
// were all recomputed, node for node and at every depth.
TEST(OccupancyMap, EditsLeaveEveryInnerNodeAsAFullRefreshWould) {
  OccupancyMap map(0.1);
  map.set_box(Box{Vec3(-8, -8, -1), Vec3(8, 8, 0)}, Occupancy::kOccupied);  // spans octants
  map.set_box(Box{Vec3(-8, -8, 0), Vec3(8, 8, 3)}, Occupancy::kFree);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  for (int scan = 0; scan < 6; ++scan) {
    const Vec3 origin(u(rng), u(rng), 1.5);
    std::vector<Vec3> points;
    for (int i = 0; i < 300; ++i) points.push_back(origin + Vec3(u(rng), u(rng), 0.1 * u(rng)));
    map.insert_scan(origin, points, 4.0);
    map.set(Vec3(u(rng), u(rng), 2.0), scan % 2 ? Occupancy::kOccupied : Occupancy::kUnknown);
  }
  octomap::OcTree full(map.tree());
  full.updateInnerOccupancy();
  std::size_t nodes = 0;
  for (auto a = map.tree().begin_tree(), b = full.begin_tree(); a != map.tree().end_tree();
       ++a, ++b) {
    ASSERT_EQ(a.getKey(), b.getKey());
    ASSERT_EQ(a.getDepth(), b.getDepth());
    ASSERT_EQ(a->getLogOdds(), b->getLogOdds()) << "depth " << a.getDepth();
    ++nodes;
  }
  EXPECT_EQ(nodes, full.calcNumNodes());
}

TEST(OccupancyMap, BtAndOtRoundTripByteExact) {
  const OccupancyMap map = small_map();
  for (const MapFormat format : {MapFormat::kBt, MapFormat::kOt}) {
    const Bytes bytes = map.to_bytes(format);
    const OccupancyMap back = OccupancyMap::from_bytes(bytes, format);
    EXPECT_EQ(back.to_bytes(format), bytes) << to_string(format);
    EXPECT_EQ(back.statistics().occupied_voxels, 8U);
    EXPECT_EQ(back.occupancy(Vec3(0.45, 0.35, 0.25)), Occupancy::kOccupied);
    EXPECT_EQ(back.occupancy(Vec3(0.85, 0.05, 0.05)), Occupancy::kFree);
  }
  // writeBinaryConst leaves the tree alone: serialising twice gives the same bytes.
  EXPECT_EQ(map.to_bytes(), map.to_bytes());
}

TEST(OccupancyMap, BlobCarriesChecksumAndRejectsCorruption) {
  const OccupancyMap map = small_map();
  core::MapBlob blob = map.to_blob("drift-7", 3, MapFormat::kBt);
  EXPECT_EQ(blob.format, "bt");
  EXPECT_EQ(blob.checksum, core::checksum64(blob.bytes));
  EXPECT_EQ(blob.checksum, map.checksum());
  EXPECT_EQ(OccupancyMap::from_blob(blob).to_bytes(), blob.bytes);
  blob.bytes[blob.bytes.size() / 2] ^= 0x40;
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_blob(blob)); }, "checksum");
  blob.format = "xyz";
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_blob(blob)); }, "accepted: bt, ot");
  expect_invalid([&] { static_cast<void>(map.to_blob("", 1)); }, "map_id");
}

TEST(OccupancyMap, MalformedTreesAreRejected) {
  const Bytes bt = small_map().to_bytes(MapFormat::kBt);
  const Bytes ot = small_map().to_bytes(MapFormat::kOt);
  expect_invalid([] { static_cast<void>(OccupancyMap::from_bytes(text("hello"), MapFormat::kBt)); },
                 "wrong header");
  // A .ot given as .bt and the other way round.
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(ot, MapFormat::kBt)); },
                 "wrong header");
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(bt, MapFormat::kOt)); },
                 "wrong header");
  const Bytes cut(bt.begin(), bt.begin() + static_cast<std::ptrdiff_t>(bt.size() - 20));
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(cut, MapFormat::kBt)); },
                 "truncated");
  const Bytes cut_ot(ot.begin(), ot.begin() + static_cast<std::ptrdiff_t>(ot.size() - 20));
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(cut_ot, MapFormat::kOt)); },
                 "truncated");
  // Cut by one byte: the walk over the tree data notices before OctoMap reads past the end.
  for (const auto& [bytes, format] :
       {std::pair{bt, MapFormat::kBt}, std::pair{ot, MapFormat::kOt}}) {
    const Bytes short_by_one(bytes.begin(), bytes.end() - 1);
    expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(short_by_one, format)); },
                   "truncated tree data");
    // A header announcing another node count than the data holds; `source` names the input.
    std::string edited(bytes.begin(), bytes.end());
    const std::size_t at = edited.find("size ");
    ASSERT_NE(at, std::string::npos);
    edited.insert(at + 5, "1");
    expect_invalid(
        [&] {
          static_cast<void>(OccupancyMap::from_bytes(text(edited), format, "peer map m1 v2"));
        },
        "peer map m1 v2: corrupt tree data");
  }
  const Bytes no_data = text("# Octomap OcTree binary file\nid OcTree\nsize 3\nres 0.1\n");
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(no_data, MapFormat::kBt)); },
                 "truncated header");
  const Bytes bad_res = text("# Octomap OcTree binary file\nid OcTree\nsize 0\nres 1e-9\ndata\n");
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(bad_res, MapFormat::kBt)); },
                 "resolution");
  const Bytes other_tree = text("# Octomap OcTree file\nid ColorOcTree\nsize 0\nres 0.1\ndata\n");
  expect_invalid([&] { static_cast<void>(OccupancyMap::from_bytes(other_tree, MapFormat::kOt)); },
                 "accepted: OcTree");
}

TEST(PointClouds, PcdRoundTripsInEveryEncoding) {
  const std::vector<Vec3> cloud = random_cloud(500, 1);
  for (const PcdEncoding e :
       {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const Bytes bytes = write_pcd(cloud, e);
    const std::vector<Vec3> back = parse_pcd(bytes);
    ASSERT_EQ(back.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) EXPECT_EQ(back[i], cloud[i]) << i;
    EXPECT_EQ(write_pcd(back, e), bytes);
  }
}

TEST(PointClouds, PcdReadsExtraFieldsAndTypes) {
  // x as double, an rgb float in between, y/z as float, intensity as uint8: skipped properly.
  std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x rgb y z intensity\nSIZE 8 4 4 4 1\nTYPE F F F F U\n"
      "COUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  Bytes bytes = text(header);
  for (int i = 0; i < 2; ++i) {
    const double x = 1.5 + i;
    const float rgb = 0.0F;
    const float y = -2.25F * static_cast<float>(i + 1);
    const float z = 7.0F;
    const std::uint8_t intensity = 9;
    const auto put = [&](const void* p, std::size_t n) {
      const auto* b = static_cast<const std::uint8_t*>(p);
      bytes.insert(bytes.end(), b, b + n);
    };
    put(&x, 8);
    put(&rgb, 4);
    put(&y, 4);
    put(&z, 4);
    put(&intensity, 1);
  }
  const std::vector<Vec3> pts = parse_pcd(bytes);
  ASSERT_EQ(pts.size(), 2U);
  EXPECT_EQ(pts[1], Vec3(2.5, -4.5, 7.0));
}

TEST(PointClouds, MalformedPcdIsRejected) {
  const std::vector<Vec3> cloud = random_cloud(50, 2);
  const Bytes bin = write_pcd(cloud, PcdEncoding::kBinary);
  const Bytes lzf = write_pcd(cloud, PcdEncoding::kBinaryCompressed);
  const Bytes ascii = write_pcd(cloud, PcdEncoding::kAscii);
  const auto cut = [](const Bytes& b, std::size_t drop) {
    return Bytes(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(b.size() - drop));
  };
  expect_invalid([&] { static_cast<void>(parse_pcd(text("ply\nformat ascii 1.0\n"))); },
                 "wrong header");
  expect_invalid([&] { static_cast<void>(parse_pcd(cut(bin, 7))); }, "truncated");
  expect_invalid([&] { static_cast<void>(parse_pcd(cut(lzf, 7))); }, "truncated");
  expect_invalid([&] { static_cast<void>(parse_pcd(cut(ascii, 30))); }, "truncated");
  // The first LZF control byte made a back reference before the start of the output.
  Bytes corrupt = lzf;
  const std::string marker = "DATA binary_compressed\n";
  const auto at = std::search(corrupt.begin(), corrupt.end(), marker.begin(), marker.end());
  ASSERT_NE(at, corrupt.end());
  *(at + static_cast<std::ptrdiff_t>(marker.size()) + 8) = 0xFF;
  expect_invalid([&] { static_cast<void>(parse_pcd(corrupt)); }, "corrupt");
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n";
  expect_invalid([&] { static_cast<void>(parse_pcd(text(head + "1 2 3\nnan 0 0\n"))); }, "NaN");
  expect_invalid([&] { static_cast<void>(parse_pcd(text(head + "1 2 3\n1 2\n"))); }, "values");
  std::string empty = head;
  empty.replace(empty.find("WIDTH 2"), 7, "WIDTH 0");
  empty.replace(empty.find("POINTS 2"), 8, "POINTS 0");
  expect_invalid([&] { static_cast<void>(parse_pcd(text(empty))); }, "empty");
  std::string no_z = head;
  no_z.replace(no_z.find("FIELDS x y z"), 12, "FIELDS x y w");
  expect_invalid([&] { static_cast<void>(parse_pcd(text(no_z + "1 2 3\n1 2 3\n"))); },
                 "x, y and z");
  std::string bad_data = head;
  bad_data.replace(bad_data.find("DATA ascii"), 10, "DATA zip");
  expect_invalid([&] { static_cast<void>(parse_pcd(text(bad_data))); }, "accepted: ascii");
  expect_invalid([] { static_cast<void>(write_pcd({}, PcdEncoding::kAscii)); }, "empty");
}

TEST(PointClouds, PlyRoundTripsAndSkipsOtherElements) {
  const std::vector<Vec3> cloud = random_cloud(300, 3);
  for (const PlyEncoding e : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
    const Bytes bytes = write_ply(cloud, e);
    const std::vector<Vec3> back = parse_ply(bytes);
    ASSERT_EQ(back.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) EXPECT_EQ(back[i], cloud[i]) << i;
    EXPECT_EQ(write_ply(back, e), bytes);
  }
  // A binary file with a face element before the vertices and double coordinates.
  Bytes b = text(
      "ply\nformat binary_little_endian 1.0\ncomment made by hand\nelement face 1\n"
      "property list uchar int vertex_indices\nelement vertex 1\nproperty uchar flag\n"
      "property double x\nproperty double y\nproperty double z\nend_header\n");
  const std::uint8_t three = 3;
  b.push_back(three);
  for (std::int32_t i = 0; i < 3; ++i) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&i);
    b.insert(b.end(), p, p + 4);
  }
  b.push_back(1);
  for (const double v : {1.0, -2.0, 3.5}) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + 8);
  }
  const std::vector<Vec3> one = parse_ply(b);
  ASSERT_EQ(one.size(), 1U);
  EXPECT_EQ(one[0], Vec3(1.0, -2.0, 3.5));
}

TEST(PointClouds, MalformedPlyIsRejected) {
  const Bytes bin = write_ply(random_cloud(20, 4), PlyEncoding::kBinaryLittleEndian);
  const Bytes ascii = write_ply(random_cloud(20, 4), PlyEncoding::kAscii);
  expect_invalid([] { static_cast<void>(parse_ply(text("VERSION 0.7\n"))); }, "wrong header");
  expect_invalid([&] { static_cast<void>(parse_ply(Bytes(bin.begin(), bin.end() - 5))); },
                 "truncated");
  expect_invalid([&] { static_cast<void>(parse_ply(Bytes(ascii.begin(), ascii.end() - 40))); },
                 "truncated");
  expect_invalid(
      [] {
        static_cast<void>(
            parse_ply(text("ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
                           "property float y\nproperty float z\nend_header\n")));
      },
      "binary_little_endian");
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  expect_invalid([&] { static_cast<void>(parse_ply(text(head + "1 nan 3\n"))); }, "NaN");
  std::string empty = head;
  empty.replace(empty.find("vertex 1"), 8, "vertex 0");
  expect_invalid([&] { static_cast<void>(parse_ply(text(empty))); }, "empty");
  expect_invalid([] { static_cast<void>(parse_ply(text("ply\nformat ascii 1.0\n"))); },
                 "end_header");
}

TEST(Meshes, ObjParsesAndSamplesTheSurface) {
  // A unit square in z = 0 as a quad (fan-triangulated), with v/vt/vn face syntax.
  const std::string obj =
      "# square\no sq\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3/1/1 -1/1/1\n";
  const Mesh mesh = parse_obj(text(obj));
  ASSERT_EQ(mesh.triangles.size(), 2U);
  const std::vector<Vec3> pts = sample_surface(mesh, 0.1);
  // Every point of the square has a sample within the spacing.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Vec3 q(u(rng), u(rng), 0.0);
    double best = 1e9;
    for (const Vec3& p : pts) best = std::min(best, (p - q).norm());
    EXPECT_LE(best, 0.1);
  }
  for (const Vec3& p : pts) EXPECT_NEAR(p.z(), 0.0, 1e-12);
}

TEST(Meshes, MalformedObjIsRejected) {
  expect_invalid([] { static_cast<void>(parse_obj(text("v 0 0 0\nv 1 0 0\n"))); }, "no faces");
  expect_invalid([] { static_cast<void>(parse_obj(text("v 0 0\n"))); }, "'v' record");
  expect_invalid([] { static_cast<void>(parse_obj(text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"))); },
                 "out of range");
  expect_invalid([] { static_cast<void>(parse_obj(text("v 0 nan 0\n"))); }, "NaN");
  expect_invalid([] { static_cast<void>(parse_obj(text("v 0 0 0\nf 1 x 2\n"))); }, "bad vertex");
  expect_invalid([] { static_cast<void>(sample_surface(Mesh{}, 0.0)); }, "spacing");
}

TEST(Import, ByExtensionWithClearErrors) {
  adit::test::TempDir dir;
  const auto write = [&](const std::string& name, const Bytes& b) {
    std::ofstream(dir / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    return dir / name;
  };
  const std::vector<Vec3> cloud = test::surface_cloud(test::tunnel_with_door(), 0.1);
  const OccupancyMap from_pcd =
      import_map(write("t.pcd", write_pcd(cloud, PcdEncoding::kBinaryCompressed)), 0.2);
  const OccupancyMap from_ply =
      import_map(write("t.ply", write_ply(cloud, PlyEncoding::kBinaryLittleEndian)), 0.2);
  EXPECT_EQ(from_pcd.to_bytes(), from_ply.to_bytes());
  const OccupancyMap from_bt = import_map(write("t.bt", from_pcd.to_bytes()), 0.0);
  EXPECT_EQ(from_bt.to_bytes(), from_pcd.to_bytes());
  const OccupancyMap from_ot = import_map(write("t.ot", from_pcd.to_bytes(MapFormat::kOt)), 0.0);
  EXPECT_EQ(from_ot.to_bytes(), from_pcd.to_bytes());
  // A box as an OBJ mesh gives the same free space as its surface cloud.
  const std::string box_obj =
      "v 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nv 0 0 2\nv 4 0 2\nv 4 3 2\nv 0 3 2\n"
      "f 1 2 3 4\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const OccupancyMap from_obj = import_map(write("box.obj", text(box_obj)), 0.2);
  EXPECT_TRUE(from_obj.is_free(Vec3(2.0, 1.5, 1.0)));
  EXPECT_TRUE(from_obj.is_occupied(Vec3(2.0, 1.5, 0.05)));
  EXPECT_TRUE(from_obj.is_unknown(Vec3(2.0, 1.5, 3.0)));
  expect_invalid([&] { static_cast<void>(import_map(dir / "missing.pcd", 0.2)); },
                 "cannot be opened");
  expect_invalid([&] { static_cast<void>(import_map(write("x.las", text("x")), 0.2)); },
                 "accepted: .bt, .ot, .pcd, .ply, .obj");
  expect_invalid([&] { static_cast<void>(import_map(dir / "t.pcd", 0.0)); }, "resolution");
  expect_invalid([&] { static_cast<void>(import_map(dir / "t.pcd", 1e-4)); }, "resolution");
}

// ---- Import defects of issue 15 (item 6), each with its case.

std::filesystem::path write_file(const adit::test::TempDir& dir, const std::string& name,
                                 const Bytes& b) {
  std::ofstream(dir / name, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return dir / name;
}

// The 12 quads of a closed box [lo, hi] as OBJ text, each vertex written as `to_file` maps it.
std::string box_obj(const Vec3& lo, const Vec3& hi, const std::function<Vec3(Vec3)>& to_file) {
  std::ostringstream out;
  out.precision(10);
  for (int k = 0; k < 8; ++k) {
    const Vec3 v(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    const Vec3 f = to_file(v);
    out << "v " << f.x() << ' ' << f.y() << ' ' << f.z() << '\n';
  }
  out << "f 1 2 4 3\nf 5 6 8 7\nf 1 2 6 5\nf 3 4 8 7\nf 1 3 7 5\nf 2 4 8 6\n";
  return out.str();
}

TEST(ImportDefects, PcdHeaderLineOfSpacesIsSkipped) {
  const std::string pcd =
      "VERSION 0.7\n   \nFIELDS x y z\n \t \nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
      "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const std::vector<Vec3> p = parse_pcd(text(pcd));
  ASSERT_EQ(p.size(), 1U);
  EXPECT_EQ(p[0], Vec3(1, 2, 3));
}

TEST(ImportDefects, HugeCountsAreRefusedByTheirLimitBeforeAllocating) {
  const std::string v3 = "property float x\nproperty float y\nproperty float z\n";
  // A binary PLY element of 1e18 records without properties (it used to loop over them).
  expect_invalid(
      [&] {
        static_cast<void>(
            parse_ply(text("ply\nformat binary_little_endian 1.0\n"
                           "element junk 1000000000000000000\nelement vertex 1\n" +
                           v3 + "end_header\n")));
      },
      "kMaxImportPoints");
  expect_invalid(
      [&] {
        static_cast<void>(
            parse_ply(text("ply\nformat binary_little_endian 1.0\n"
                           "element vertex 100000000000000\n" +
                           v3 + "end_header\n")));
      },
      "element 'vertex' count: 100000000000000 is over the limit of 50000000 (kMaxImportPoints)");
  expect_invalid(
      [&] {
        static_cast<void>(
            parse_ply(text("ply\nformat binary_little_endian 1.0\n"
                           "element vertex 99999999999999999999999\n" +
                           v3 + "end_header\n")));
      },
      "kMaxImportPoints");
  // Under the limit, but more than the data holds: truncated before the points are allocated.
  for (const char* format : {"ascii", "binary_little_endian"}) {
    expect_invalid(
        [&] {
          static_cast<void>(
              parse_ply(text(std::string("ply\nformat ") + format +
                             " 1.0\nelement vertex 40000000\n" + v3 + "end_header\n1 2 3\n")));
        },
        "truncated: the elements up to 'vertex' (40000000 vertices) need at least");
  }
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  expect_invalid(
      [&] {
        static_cast<void>(
            parse_pcd(text(head + "WIDTH 1000000000\nHEIGHT 1\nPOINTS 1000000000\nDATA binary\n")));
      },
      "pcd WIDTH: 1000000000 is over the limit of 50000000 (kMaxImportPoints)");
  expect_invalid(
      [&] {
        static_cast<void>(
            parse_pcd(text(head + "WIDTH 40000 \nHEIGHT 40000\nPOINTS 1600000000\nDATA binary\n")));
      },
      "kMaxImportPoints");
  for (const char* data : {"ascii", "binary"}) {
    expect_invalid(
        [&] {
          static_cast<void>(parse_pcd(text(
              head + "WIDTH 40000000\nHEIGHT 1\nPOINTS 40000000\nDATA " + data + "\n1 2 3\n")));
        },
        "truncated: ");
  }
  // binary_compressed claiming 480 MB from 6 bytes of LZF data.
  Bytes lzf = text(head + "WIDTH 40000000\nHEIGHT 1\nPOINTS 40000000\nDATA binary_compressed\n");
  for (const std::uint32_t v : {6U, 480'000'000U}) {
    const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
    lzf.insert(lzf.end(), b, b + 4);
  }
  lzf.insert(lzf.end(), 6, 0);
  expect_invalid([&] { static_cast<void>(parse_pcd(lzf)); }, "cannot hold 480000000");
  std::string count = head;
  count.replace(count.find("COUNT 1 1 1"), 11, "COUNT 1 1 100000");
  expect_invalid([&] { static_cast<void>(parse_pcd(text(count))); }, "kMaxPcdFieldCount");
}

TEST(ImportDefects, PcdWhosePointsDisagreeWithItsDataIsRefused) {
  const std::vector<Vec3> cloud = random_cloud(50, 9);
  for (const PcdEncoding e :
       {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string file = [&] {
      const Bytes b = write_pcd(cloud, e);
      return std::string(b.begin(), b.end());
    }();
    const auto with_points = [&](const std::string& n) {
      std::string f = file;
      f.replace(f.find("WIDTH 50"), 8, "WIDTH " + n);
      f.replace(f.find("POINTS 50"), 9, "POINTS " + n);
      return text(f);
    };
    // POINTS smaller than the data: refused, not half imported.
    const char* smaller = e == PcdEncoding::kBinaryCompressed ? "corrupt" : "inconsistent";
    expect_invalid([&] { static_cast<void>(parse_pcd(with_points("25"))); }, smaller);
    // POINTS larger than the data.
    const char* larger = e == PcdEncoding::kBinaryCompressed ? "corrupt" : "truncated";
    expect_invalid([&] { static_cast<void>(parse_pcd(with_points("51"))); }, larger);
    // Data after the data section.
    Bytes longer = text(file);
    const std::string more = e == PcdEncoding::kAscii ? "1 2 3\n" : "0123456789ab";
    longer.insert(longer.end(), more.begin(), more.end());
    expect_invalid([&] { static_cast<void>(parse_pcd(longer)); }, "inconsistent");
    EXPECT_EQ(parse_pcd(text(file)).size(), 50U);
  }
}

TEST(ImportDefects, DetachedPointsAreDroppedAndCountedNotFatal) {
  adit::test::TempDir dir;
  const std::vector<Vec3> cloud = test::surface_cloud(test::tunnel_with_door(), 0.1);
  const ImportedMap clean = import_map(
      write_file(dir, "clean.pcd", write_pcd(cloud, PcdEncoding::kBinary)), 0.2, ImportOptions{});
  EXPECT_TRUE(clean.report.dropped.empty());
  EXPECT_EQ(clean.report.points_read, cloud.size());
  EXPECT_EQ(clean.report.points_used, cloud.size());
  // One point 5 km away; five at z = -128 m below the tunnel (floor at z = 0).
  std::vector<Vec3> noisy = cloud;
  noisy.insert(noisy.begin() + 7, Vec3(5000.0, 0.0, 1.0));
  for (int k = 0; k < 5; ++k) noisy.push_back(Vec3(2.0 * k, 0.5, -128.0));
  const ImportedMap r = import_map(
      write_file(dir, "noisy.pcd", write_pcd(noisy, PcdEncoding::kBinary)), 0.2, ImportOptions{});
  EXPECT_EQ(r.report.points_read, cloud.size() + 6);
  EXPECT_EQ(r.report.points_used, cloud.size());
  EXPECT_EQ(r.report.dropped_count(), 6U);
  ASSERT_EQ(r.report.dropped.size(), 2U);
  EXPECT_EQ(r.report.dropped[0].count, 1U);
  EXPECT_NE(r.report.dropped[0].reason.find("20 m along x"), std::string::npos);
  EXPECT_EQ(r.report.dropped[1].count, 5U);
  EXPECT_NE(r.report.dropped[1].reason.find("along z"), std::string::npos);
  EXPECT_EQ(r.map.to_bytes(), clean.map.to_bytes());  // as if they had never been there
  EXPECT_NE(r.report.summary().find("; 5 points detached"), std::string::npos)
      << r.report.summary();
}

TEST(ImportDefects, ExtentIsCheckedAgainstItsLimits) {
  adit::test::TempDir dir;
  // A line of points every 10 m (no detached one) 4 km long: 40,000 voxels of 0.1 m.
  std::vector<Vec3> line;
  for (int k = 0; k <= 400; ++k) line.push_back(Vec3(10.0 * k, 0, 0));
  const auto f = write_file(dir, "line.ply", write_ply(line, PlyEncoding::kBinaryLittleEndian));
  expect_invalid([&] { static_cast<void>(import_map(f, 0.1, ImportOptions{})); },
                 "more than 32000 voxels of 0.1 m from the origin (kMaxVoxelsFromOrigin)");
  EXPECT_NO_THROW(static_cast<void>(import_map(f, 0.5, ImportOptions{})));
  // The edges of a 300 m cube: 1500^3 voxels of 0.2 m.
  std::vector<Vec3> cube;
  for (int k = 0; k <= 30; ++k) {
    for (const Vec3& d : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)})
      cube.push_back(10.0 * k * d);
  }
  const auto c = write_file(dir, "cube.pcd", write_pcd(cube, PcdEncoding::kAscii));
  expect_invalid([&] { static_cast<void>(import_map(c, 0.2, ImportOptions{})); },
                 "(kMaxCloudCells)");
}

TEST(ImportDefects, MillimetreMeshIsRefusedBeforeSamplingAndImportsWithItsScale) {
  adit::test::TempDir dir;
  const Vec3 lo(0, 0, 0);
  const Vec3 hi(8, 6, 3);
  const auto f = write_file(dir, "box_mm.obj",
                            text(box_obj(lo, hi, [](const Vec3& v) { return Vec3(v * 1000.0); })));
  // Read as metres it is 8 km long: refused by the extent, before any sample is made.
  expect_invalid([&] { static_cast<void>(import_map(f, 0.2, ImportOptions{})); },
                 "kMaxVoxelsFromOrigin");
  expect_invalid([&] { static_cast<void>(import_map(f, 0.2, ImportOptions{})); }, "scale mm");
  const ImportedMap mm = import_map(f, 0.2, ImportOptions{UpAxis::kZ, parse_scale("mm")});
  EXPECT_TRUE(mm.map.is_free(Vec3(4.0, 3.0, 1.5)));
  EXPECT_TRUE(mm.map.is_occupied(Vec3(4.0, 3.0, 0.05)));
  ASSERT_TRUE(mm.report.extent);
  EXPECT_NEAR(mm.report.extent->max.x(), 8.0, 1e-9);
  EXPECT_EQ(mm.report.points_read, 8U);
  EXPECT_EQ(mm.report.triangles_read, 12U);
  // One point per voxel the surface passes through: 2 (8 x 6 + 8 x 3 + 6 x 3) m^2 at 0.2 m.
  EXPECT_GT(mm.report.points_used, 4'000U);
  EXPECT_LT(mm.report.points_used, 6'000U);
  // The same box in metres gives the same map.
  const auto m = write_file(dir, "box.obj", text(box_obj(lo, hi, [](const Vec3& v) { return v; })));
  EXPECT_EQ(import_map(m, 0.2).to_bytes(), mm.map.to_bytes());
}

TEST(ImportDefects, YUpMeshesAreTurnedZUp) {
  adit::test::TempDir dir;
  // A drift 8 m long, 6 m wide, 3 m high; written Y up: file (x, y, z) = map (x, z, -y).
  const auto f = write_file(dir, "y_up.obj", text(box_obj(Vec3(0, 0, 0), Vec3(8, 6, 3), [](Vec3 v) {
                              return Vec3(v.x(), v.z(), -v.y());
                            })));
  const ImportedMap y = import_map(f, 0.2, ImportOptions{parse_up_axis("Y"), 1.0});
  ASSERT_TRUE(y.report.extent);
  EXPECT_NEAR(y.report.extent->min.z(), 0.0, 1e-9);
  EXPECT_NEAR(y.report.extent->max.z(), 3.0, 1e-9);
  EXPECT_NEAR(y.report.extent->max.y(), 6.0, 1e-9);
  EXPECT_TRUE(y.map.is_occupied(Vec3(4.0, 3.0, 0.05)));  // the floor is down
  EXPECT_TRUE(y.map.is_free(Vec3(4.0, 3.0, 1.5)));
  const auto m = write_file(dir, "z_up.obj",
                            text(box_obj(Vec3(0, 0, 0), Vec3(8, 6, 3), [](Vec3 v) { return v; })));
  EXPECT_EQ(import_map(m, 0.2).to_bytes(), y.map.to_bytes());
  // Read as Z up, it stands 6 m tall on its side.
  const ImportedMap z = import_map(f, 0.2, ImportOptions{});
  EXPECT_NEAR(z.report.extent->min.z(), -6.0, 1e-9);
}

TEST(ImportDefects, OptionsAreParsedWithClearErrors) {
  EXPECT_EQ(parse_up_axis("z"), UpAxis::kZ);
  EXPECT_EQ(parse_up_axis("y"), UpAxis::kY);
  EXPECT_EQ(to_string(UpAxis::kY), "y");
  EXPECT_DOUBLE_EQ(parse_scale("m"), 1.0);
  EXPECT_DOUBLE_EQ(parse_scale("CM"), 0.01);
  EXPECT_DOUBLE_EQ(parse_scale("mm"), 0.001);
  EXPECT_DOUBLE_EQ(parse_scale("0.0254"), 0.0254);
  expect_invalid([] { static_cast<void>(parse_up_axis("x")); }, "accepted: z, y");
  for (const char* bad : {"furlong", "0", "-1", "1e9", "", "nan"}) {
    expect_invalid([&] { static_cast<void>(parse_scale(bad)); }, "accepted: m, cm, mm");
  }
  expect_invalid([] { ImportOptions{UpAxis::kZ, 0.0}.validate(); }, "ImportOptions.scale");
  adit::test::TempDir dir;
  const auto f = write_file(dir, "a.pcd", write_pcd(random_cloud(20, 1), PcdEncoding::kAscii));
  expect_invalid(
      [&] {
        static_cast<void>(import_map(f, 0.2, ImportOptions{UpAxis::kZ, -2.0}));
      },
      "ImportOptions.scale");
}

TEST(FreeSpace, EnclosedVoxelsAreFreeAndRockStaysUnknown) {
  const OccupancyMap map = map_from_points(test::surface_cloud(test::tunnel_with_door(), 0.1), 0.2);
  EXPECT_TRUE(map.is_free(Vec3(5.0, 0.0, 1.5)));       // inside the tunnel
  EXPECT_TRUE(map.is_free(Vec3(15.0, 0.9, 1.0)));      // in the door
  EXPECT_TRUE(map.is_occupied(Vec3(5.0, 0.0, 0.05)));  // floor
  EXPECT_FALSE(map.is_free(Vec3(15.0, -1.0, 1.0)));    // inside the dividing wall
  EXPECT_TRUE(map.is_unknown(Vec3(5.0, 0.0, 4.5)));    // rock above the roof
  EXPECT_TRUE(map.is_unknown(Vec3(5.0, 3.5, 1.5)));    // rock beside the tunnel
  EXPECT_TRUE(map.is_unknown(Vec3(-2.0, 0.0, 1.5)));   // beyond the closed end
  expect_invalid([] { static_cast<void>(map_from_points({}, 0.2)); }, "empty");
  const std::vector<Vec3> bad{Vec3(0, 0, 0), Vec3(0, std::nan(""), 0)};
  expect_invalid([&] { static_cast<void>(map_from_points(bad, 0.2)); }, "NaN");
  const std::vector<Vec3> far{Vec3(0, 0, 0), Vec3(1e5, 0, 0)};
  expect_invalid([&] { static_cast<void>(map_from_points(far, 0.1)); }, "coarser resolution");
  FreeSpaceRule rule;
  rule.min_horizontal_hits = 9;
  expect_invalid([&] { rule.validate(); }, "min_horizontal_hits");
}

TEST(FreeSpace, ClosesTheScanInMetresNotVoxels) {
  // A tunnel scanned about every 0.5 m (0.493 m along x), mapped at 0.1 m: one voxel of
  // closing leaves gaps between the points' squares, and the rays through them leave the
  // tunnel unknown; the closing from the spacing (1.5 x 0.493 m: 7 voxels) encloses it.
  const std::vector<Vec3> cloud = test::surface_cloud(test::tunnel_with_door(), 0.5);
  EXPECT_EQ(FreeSpaceRule{}.close_voxels(cloud, 0.1), 7);
  const auto free_on_axis = [](const OccupancyMap& map) {
    int n = 0;
    for (double x = 0.55; x < 14.5; x += 0.1) n += map.is_free(Vec3(x, 0.25, 1.55)) ? 1 : 0;
    return n;
  };
  const OccupancyMap spaced = map_from_points(cloud, 0.1);
  EXPECT_EQ(free_on_axis(spaced), 140);
  EXPECT_TRUE(spaced.is_unknown(Vec3(5.0, 0.0, 4.0)));   // rock above the roof
  EXPECT_TRUE(spaced.is_unknown(Vec3(5.0, 3.2, 1.5)));   // rock beside the tunnel
  EXPECT_TRUE(spaced.is_unknown(Vec3(-1.2, 0.0, 1.5)));  // beyond the closed end
  FreeSpaceRule one_voxel;
  one_voxel.close_radius_m = 0.1;
  EXPECT_EQ(one_voxel.close_voxels(cloud, 0.1), 1);
  EXPECT_LT(free_on_axis(map_from_points(cloud, 0.1, one_voxel)), 70);
  FreeSpaceRule bad;
  bad.close_radius_m = -0.1;
  expect_invalid([&] { bad.validate(); }, "close_radius_m");
  bad.close_radius_m = 2.5;
  expect_invalid([&] { bad.validate(); }, "close_radius_m");
}

TEST(FreeSpace, AnOpenTopIsNotEnclosedInALowBox) {
  // A 3 m deep trench (floor and walls, no roof): the box of the cloud is lower than
  // max_vertical_span_m, yet nothing closes the space above the floor.
  std::vector<Vec3> cloud;
  for (const Vec3& p : test::surface_cloud({Box{Vec3(0, -2, 0), Vec3(10, 2, 3)}}, 0.1)) {
    if (p.z() < 2.95) cloud.push_back(p);
  }
  const OccupancyMap map = map_from_points(cloud, 0.2);
  EXPECT_TRUE(map.is_occupied(Vec3(5.0, 0.0, 0.05)));
  EXPECT_TRUE(map.is_unknown(Vec3(5.0, 0.0, 1.5)));
  // The same trench with a roof is a drift.
  EXPECT_TRUE(map_from_points(test::surface_cloud({Box{Vec3(0, -2, 0), Vec3(10, 2, 3)}}, 0.1), 0.2)
                  .is_free(Vec3(5.0, 0.0, 1.5)));
}

TEST(RealData, ImportsTheFreiburgOctoMap) {
  ADIT_REQUIRE_DATA(file, "maps/fr078/fr_078_tidyup.bt");
  const OccupancyMap map = import_map(file, 0.0);
  EXPECT_DOUBLE_EQ(map.resolution(), 0.05);
  EXPECT_EQ(map.statistics().tree_nodes, 1'054'880U);
  const Bytes bytes = map.to_bytes();
  EXPECT_EQ(OccupancyMap::from_bytes(bytes, MapFormat::kBt).to_bytes(), bytes);
  const MapStatistics s = map.statistics();
  EXPECT_GT(s.occupied_voxels, 10'000U);
  EXPECT_GT(s.free_voxels, s.occupied_voxels);
}

// Peak resident memory of this process since the last reset_peak_rss(), kB (VmHWM).
std::size_t peak_rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoul(line.substr(6));
  }
  return 0;
}

// Resets VmHWM to the current RSS (Linux >= 4.0); false where that is not allowed.
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

// The SubT cave tiles (Blender exports, Y up, in metres: each tile's floor lies at y ~ 0 and
// its ceiling up to 48-67 m above, over 261 x 114 m (straight) and 183 x 153 m (corner01); in
// centimetres or millimetres a cave would be 2.6 m or 26 cm long). Imported with up = y at
// 0.5 m within a bounded memory: the peak RSS grows by at most kBoundMb over the import
// (heap freed before returned first, so that one tile's import does not hide the next's).
TEST(RealData, SubtCaveTilesImportYUpInMetresWithinBoundedMemory) {
  constexpr std::size_t kBoundMb = 300;
  for (const char* name : {"straight", "corner01"}) {
    const std::string relative = std::string("maps/subt_cave/") + name + ".obj";
    ADIT_REQUIRE_DATA(file, relative);
    malloc_trim(0);
    const bool measured = reset_peak_rss();
    const std::size_t before = peak_rss_kb();
    const ImportedMap imported = import_map(file, 0.5, ImportOptions{UpAxis::kY, 1.0});
    const std::size_t peak = peak_rss_kb();
    const ImportReport& r = imported.report;
    std::cout << name << ": " << r.summary() << "; peak RSS +" << (peak - before) / 1024 << " MB\n";
    if (measured) {
      EXPECT_LE(peak - before, kBoundMb * 1024) << name;
    } else {
      ADD_FAILURE() << "/proc/self/clear_refs cannot reset the peak RSS";
    }
    ASSERT_TRUE(r.extent);
    // Up is the file's y: the floor lies within a few metres of z = 0, the cave rises above.
    EXPECT_GT(r.extent->min.z(), -10.0) << name;
    EXPECT_LT(r.extent->min.z(), 0.0) << name;
    EXPECT_GT(r.extent->max.z(), 40.0) << name;
    EXPECT_LT(r.extent->max.z(), 70.0) << name;
    EXPECT_GT(r.extent->max.x() - r.extent->min.x(), 150.0) << name;
    EXPECT_EQ(r.dropped_count(), 0U) << name;
    const MapStatistics s = imported.map.statistics();
    EXPECT_GT(s.occupied_voxels, 100'000U) << name;
    EXPECT_GT(s.free_voxels, 0U) << name;
  }
}

// The Jinchuan merge holds one detached point (y = 136 m, 118 m past the rest, and z = -59 m,
// 56 m below the floor): dropped and counted; the raw scan of the later visit 13 (its
// binary_compressed data padded with zeros, as PCL writes it).
TEST(RealData, JinchuanImportsDropTheirDetachedPoints) {
  ADIT_REQUIRE_DATA(file, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  const ImportedMap imported = import_map(file, 0.5, ImportOptions{});
  const ImportReport& r = imported.report;
  std::cout << r.summary() << "\n";
  EXPECT_EQ(r.points_read, 41'238U);
  // Then the statistical outlier filter: a few isolated points (edges of the downsampled
  // cloud), at most 2 % of it; none without the filter.
  ASSERT_EQ(r.dropped.size(), 2U);
  EXPECT_EQ(r.dropped[0].count, 1U);
  EXPECT_NE(r.dropped[0].reason.find("along y"), std::string::npos);
  EXPECT_NE(r.dropped[1].reason.find("isolated"), std::string::npos);
  EXPECT_LT(r.dropped[1].count, 41'238U / 50);
  EXPECT_EQ(r.points_used, 41'237U - r.dropped[1].count);
  ImportOptions unfiltered;
  unfiltered.remove_outliers = false;
  EXPECT_EQ(import_map(file, 0.5, unfiltered).report.points_used, 41'237U);
  ADIT_REQUIRE_DATA(raw, "maps/jinchuan_mine/2025-05-13-10-25-38.pcd");
  const ImportedMap scan = import_map(raw, 0.5, ImportOptions{});
  std::cout << scan.report.summary() << "\n";
  EXPECT_EQ(scan.report.points_read, 239'171U);
  ASSERT_GE(scan.report.dropped.size(), 1U);
  EXPECT_EQ(scan.report.dropped[0].count, 13U);  // 13 points more than 20 m past the scan's x
  EXPECT_LT(scan.report.dropped_count(), 239'171U / 50);
}

}  // namespace
}  // namespace adit::mapping
