#include "adit/sim/scenario.hpp"
#include "adit/sim/scenario_cli.hpp"
#include "adit/sim/world.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

namespace adit::sim {
namespace {

// Scenarios generated (and written) lazily, once per test process: ctest runs every test in
// its own process, so each test pays only for the scenarios it uses.
class ScenarioFiles : public ::testing::Test {
 protected:
  static const Scenario& generated(const std::string& name) {
    static std::map<std::string, Scenario> cache;
    auto it = cache.find(name);
    if (it == cache.end()) it = cache.emplace(name, generate_scenario(name)).first;
    return it->second;
  }
  // The folder of the scenario's files (written on first use; building the OctoMap takes s).
  static std::filesystem::path folder(const std::string& name) {
    static const test::TempDir dir;
    static std::set<std::string> written;
    if (written.insert(name).second) {
      Scenario copy = generated(name);
      write_scenario(copy, dir / name);
    }
    return dir / name;
  }

  // Distance from `from` along `dir` to the mesh, or +inf.
  static double hit(const TriangleMesh& mesh, const core::Vec3& from, const core::Vec3& dir,
                    double range = 100.0) {
    return RayCaster(mesh).cast(from, dir.normalized(), range).value_or(1e9);
  }
  // Distance from a point 2 m in front of the ROI's centroid back to the surface.
  static double roi_depth(const TriangleMesh& mesh, const ScenarioTask& task) {
    const core::Vec3 n = task.roi.normal();
    return hit(mesh, task.roi.centroid() + 2.0 * n, -n, 10.0);
  }
};

class ScenarioRoundTrip : public ScenarioFiles,
                          public ::testing::WithParamInterface<std::string> {};

TEST_P(ScenarioRoundTrip, FilesLoadBackToTheGeneratedScenario) {
  const std::string name = GetParam();
  const Scenario& g = generated(name);
  const Scenario l = load_scenario(folder(name));
  EXPECT_EQ(l.name, name);
  EXPECT_EQ(l.description, g.description);
  EXPECT_EQ(l.seed, g.seed);
  EXPECT_DOUBLE_EQ(l.map_resolution, g.map_resolution);
  EXPECT_EQ(l.historical_map_path, folder(name) / "historical.bt");
  EXPECT_EQ(l.survey, g.survey);
  ASSERT_EQ(l.tasks.size(), g.tasks.size());
  for (std::size_t i = 0; i < l.tasks.size(); ++i) {
    EXPECT_EQ(l.tasks[i].name, g.tasks[i].name);
    EXPECT_EQ(l.tasks[i].roi.vertices(), g.tasks[i].roi.vertices());
    EXPECT_EQ(l.tasks[i].platform, g.tasks[i].platform);
    EXPECT_EQ(l.tasks[i].expected, g.tasks[i].expected);
    EXPECT_DOUBLE_EQ(l.tasks[i].camera.alpha(), g.tasks[i].camera.alpha());
    EXPECT_DOUBLE_EQ(l.tasks[i].camera.d_view(), g.tasks[i].camera.d_view());
  }
  ASSERT_EQ(l.robots.size(), g.robots.size());
  for (std::size_t i = 0; i < l.robots.size(); ++i) {
    EXPECT_EQ(l.robots[i].name, g.robots[i].name);
    EXPECT_EQ(l.robots[i].start.position, g.robots[i].start.position);
    EXPECT_EQ(l.robots[i].limits.kind, g.robots[i].limits.kind);
    EXPECT_DOUBLE_EQ(l.robots[i].limits.max_speed, g.robots[i].limits.max_speed);
  }
  for (const auto& [loaded, made] :
       {std::pair{&l.historical, &g.historical}, std::pair{&l.truth, &g.truth}}) {
    ASSERT_EQ(loaded->triangles, made->triangles);
    ASSERT_EQ(loaded->vertices.size(), made->vertices.size());
    for (std::size_t v = 0; v < made->vertices.size(); v += 97) {
      EXPECT_LT((loaded->vertices[v] - made->vertices[v]).norm(), 1e-6);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllScenarios, ScenarioRoundTrip, ::testing::ValuesIn(scenario_names()));

TEST_F(ScenarioFiles, EveryScenarioIsConsistent) {
  for (const auto& name : scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario& s = generated(name);
    const World truth{s.truth};
    const World history{s.historical};
    ASSERT_FALSE(s.tasks.empty());
    ASSERT_FALSE(s.robots.empty());
    for (const auto& r : s.robots) {
      EXPECT_FALSE(truth.in_collision(r.start.position, r.limits)) << r.name;
      EXPECT_FALSE(history.in_collision(r.start.position, r.limits)) << r.name;
    }
    for (const auto& t : s.tasks) {
      // The ROI lies on the historical surface and faces into free space.
      EXPECT_NEAR(roi_depth(s.historical, t), 2.0, 0.1) << t.name;
      EXPECT_GT(history.clearance(t.roi.centroid() + 1.0 * t.roi.normal()), 0.8) << t.name;
    }
  }
}

TEST_F(ScenarioFiles, HistoricalOctomapHasFreeOccupiedAndUnknownWhereTheMeshSaysSo) {
  const Scenario& s = generated("nominal");
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(folder("nominal").string() + "/historical.bt"));
  EXPECT_DOUBLE_EQ(tree.getResolution(), s.map_resolution);
  const auto occupied = [&](double x, double y, double z) {
    const auto* node = tree.search(x, y, z);
    return node == nullptr ? -1 : (tree.isNodeOccupied(node) ? 1 : 0);
  };
  int checked = 0;
  for (double x = 3.0; x < 38.0; x += 2.5) {
    EXPECT_EQ(occupied(x, 0.0, 1.5), 0) << x;   // drift axis: free
    EXPECT_EQ(occupied(x, 1.0, 0.5), 0) << x;   // inside the drift: free
    EXPECT_EQ(occupied(x, 3.0, 1.5), -1) << x;  // inside the rock: unknown
    // Along a ray to the wall, the map's first occupied voxel is where the mesh is.
    for (const core::Vec3& dir : {core::Vec3(0, 1, 0), core::Vec3(0, -1, 0.3), core::Vec3(0, 0, 1),
                                  core::Vec3(0.3, 0.5, -0.5)}) {
      const core::Vec3 o(x, 0.0, 1.5);
      const double mesh_d = hit(s.historical, o, dir);
      octomap::point3d end;
      ASSERT_TRUE(tree.castRay(octomap::point3d(x, 0.0, 1.5),
                               octomap::point3d(dir.x(), dir.y(), dir.z()), end, false, 10.0));
      const double map_d = (end - octomap::point3d(x, 0.0, 1.5)).norm();
      EXPECT_NEAR(map_d, mesh_d, 2.0 * s.map_resolution) << x;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
  // Nearly all of the drift's air, away from the walls, is known free.
  int inside = 0;
  int known_free = 0;
  for (double x = 3.0; x < 37.0; x += 0.37) {
    for (double y = -1.6; y <= 1.6; y += 0.3) {
      for (double z = 0.3; z <= 3.2; z += 0.3) {
        ++inside;
        known_free += occupied(x, y, z) == 0 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(known_free, 0.97 * inside) << known_free << " of " << inside;
}

TEST_F(ScenarioFiles, RecedingSurfaceIsFurtherInTheTrueWorld) {
  const Scenario& s = generated("receding");
  ASSERT_EQ(s.tasks.size(), 1U);
  const double history = roi_depth(s.historical, s.tasks[0]);
  const double truth = roi_depth(s.truth, s.tasks[0]);
  EXPECT_NEAR(history, 2.0, 0.05);
  EXPECT_GE(truth - history, 1.0);
  EXPECT_LE(truth - history, 2.0);
  // The historical OctoMap holds the slab face too.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(folder("receding").string() + "/historical.bt"));
  const core::Vec3 o = s.tasks[0].roi.centroid() + 2.0 * s.tasks[0].roi.normal();
  const core::Vec3 d = -s.tasks[0].roi.normal();
  octomap::point3d end;
  ASSERT_TRUE(tree.castRay(octomap::point3d(o.x(), o.y(), o.z()),
                           octomap::point3d(d.x(), d.y(), d.z()), end, false, 10.0));
  EXPECT_NEAR((end - octomap::point3d(o.x(), o.y(), o.z())).norm(), 2.0, 0.2);
}

TEST_F(ScenarioFiles, NominalIsUnchanged) {
  const Scenario& s = generated("nominal");
  EXPECT_EQ(s.historical.vertices, s.truth.vertices);
  EXPECT_EQ(s.historical.triangles, s.truth.triangles);
  EXPECT_EQ(s.tasks[0].expected, core::ResultStatus::kCompleted);
  EXPECT_NEAR(s.tasks[0].roi.area(), 12.0, 1e-9);
}

TEST_F(ScenarioFiles, RockfallBlocksTheStraightRouteAndOnlyOneVariantHasABypass) {
  const core::Vec3 start(2.0, 0.0, 0.8);
  for (const std::string name : {"rockfall", "rockfall_dead_end"}) {
    SCOPED_TRACE(name);
    const Scenario& s = generated(name);
    EXPECT_NEAR(hit(s.historical, start, core::Vec3::UnitX()), 42.0, 0.1);  // end wall
    EXPECT_LT(hit(s.truth, start, core::Vec3::UnitX()), 20.0);              // the fall
    EXPECT_GT(hit(s.truth, core::Vec3(23.5, 0, 0.8), core::Vec3::UnitX()), 5.0);
  }
  // The bypass: along the cross-cuts and the parallel drift, clear in the true world.
  const Scenario& loop = generated("rockfall");
  const core::Path bypass = {
      {10, 0, 0.8}, {10, 12, 0.8}, {34, 12, 0.8}, {34, 0, 0.8}, {40, 0, 0.8}};
  const World truth{loop.truth};
  for (std::size_t i = 1; i < bypass.size(); ++i) {
    const core::Vec3 d = bypass[i] - bypass[i - 1];
    EXPECT_GT(hit(loop.truth, bypass[i - 1], d, d.norm()), d.norm()) << i;
    for (double f = 0.0; f <= 1.0; f += 0.05) {
      EXPECT_FALSE(truth.in_collision(bypass[i - 1] + f * d, core::PlatformLimits::quadruped()));
    }
  }
  EXPECT_EQ(loop.tasks[0].expected, core::ResultStatus::kCompleted);
  const Scenario& dead = generated("rockfall_dead_end");
  EXPECT_LT(hit(dead.truth, core::Vec3(10, 0, 0.8), core::Vec3::UnitY()), 2.1);
  EXPECT_EQ(dead.tasks[0].expected, core::ResultStatus::kUnreachable);
}

TEST_F(ScenarioFiles, ObstacleStandsWhereSomeViewPosesAre) {
  const Scenario& s = generated("obstacle");
  const World truth{s.truth};
  const World history{s.historical};
  const auto limits = core::PlatformLimits::quadruped();
  const core::Vec3 n = s.tasks[0].roi.normal();
  int blocked = 0;
  int free = 0;
  // Candidate view poses: 2 m in front of the ROI, across its width, at camera heights.
  for (double x = 18.2; x <= 23.8; x += 0.2) {
    for (const double z : {0.5, 0.8, 1.2}) {
      const core::Vec3 p = core::Vec3(x, 2.0, z) + 2.0 * n;
      EXPECT_FALSE(history.in_collision(p, limits));
      (truth.in_collision(p, limits) ? blocked : free)++;
    }
  }
  EXPECT_GT(blocked, 0);
  EXPECT_GT(free, blocked);
}

TEST_F(ScenarioFiles, MineIsANetworkOfSeveralHundredMetresWithTenRois) {
  const Scenario& s = generated("mine");
  EXPECT_GE(s.tasks.size(), 10U);
  // Drift length = floor area / drift width (4 m).
  double floor_area = 0.0;
  for (const auto& t : s.truth.triangles) {
    const core::Vec3& a = s.truth.vertices[t[0]];
    const core::Vec3 n = (s.truth.vertices[t[1]] - a).cross(s.truth.vertices[t[2]] - a);
    if (std::abs(a.z()) < 1e-9 && n.z() > 0.0 && std::abs(n.normalized().z()) > 0.999) {
      floor_area += 0.5 * n.norm();
    }
  }
  EXPECT_GT(floor_area / 4.0, 300.0);
  int ground = 0;
  for (const auto& r : s.robots) ground += r.limits.kind == core::PlatformKind::kGround ? 1 : 0;
  EXPECT_GE(ground, 3);
  // Names are unique (the server keys tasks by them).
  std::set<std::string> names;
  for (const auto& t : s.tasks) names.insert(t.name);
  EXPECT_EQ(names.size(), s.tasks.size());
}

TEST_F(ScenarioFiles, LoaderNamesTheBadFieldOrFile) {
  const auto manifest_of = [&](const std::string& name) {
    std::ifstream in(folder(name) / "scenario.json");
    return nlohmann::json::parse(in);
  };
  const test::TempDir tmp;
  // Copies the nominal scenario into a fresh folder with `edit` applied to its manifest.
  int copies = 0;
  const auto broken = [&](const std::function<void(nlohmann::json&)>& edit) {
    const auto dir = tmp / ("s" + std::to_string(copies++));
    std::filesystem::copy(folder("nominal"), dir);
    auto j = manifest_of("nominal");
    edit(j);
    std::ofstream(dir / "scenario.json") << j.dump();
    return dir;
  };
  const auto expect_error = [&](const std::filesystem::path& dir, const std::string& needle) {
    try {
      (void)load_scenario(dir);
      ADD_FAILURE() << "expected std::invalid_argument mentioning '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(tmp / "absent", "scenario.json");
  expect_error(broken([](auto& j) { j["version"] = 2; }), "$.version");
  expect_error(broken([](auto& j) { j["format"] = "other"; }), "$.format");
  expect_error(broken([](auto& j) { j["tasks"][0].erase("camera"); }), "$.tasks[0].camera");
  expect_error(broken([](auto& j) {
                 j["tasks"][0]["roi"] = {{0, 0, 0}, {1, 0, 0}};
               }),
               "$.tasks[0].roi");
  expect_error(broken([](auto& j) { j["tasks"][0]["camera"]["alpha_deg"] = 200; }),
               "$.tasks[0].camera");
  expect_error(broken([](auto& j) { j["tasks"][0]["platform"] = "boat"; }), "$.tasks[0].platform");
  expect_error(broken([](auto& j) { j["robots"][0]["limits"]["max_speed"] = -1; }),
               "$.robots[0].limits");
  expect_error(broken([](auto& j) {
                 j["robots"][0]["start"]["position"] = {1, 2};
               }),
               "$.robots[0].start.position");
  expect_error(broken([](auto& j) { j["true_mesh"] = "nope.obj"; }), "$.true_mesh");
  expect_error(broken([](auto& j) { j["historical_map"]["file"] = "historical.obj"; }),
               "$.historical_map.file");
  expect_error(broken([](auto& j) { j["tasks"] = nlohmann::json::array(); }), "$.tasks");
  {
    const auto dir = broken([](auto&) {});
    std::ofstream(dir / "scenario.json") << "{ not json";
    expect_error(dir, "malformed JSON");
  }
  {
    const auto dir = broken([](auto&) {});
    std::ofstream(dir / "true.obj") << "v 0 0 0\nf 1 2 3\n";
    expect_error(dir, "true.obj");
  }
}

TEST(ScenarioGenerator, DeterministicPerSeedAndRejectsUnknownNames) {
  const Scenario a = generate_scenario("rockfall", 5);
  const Scenario b = generate_scenario("rockfall", 5);
  const Scenario c = generate_scenario("rockfall", 6);
  EXPECT_EQ(a.truth.vertices, b.truth.vertices);
  EXPECT_NE(a.truth.vertices, c.truth.vertices);
  try {
    (void)generate_scenario("volcano");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("accepted: nominal"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)build_historical_octree(a.historical, {}, 0.1), std::invalid_argument);
  EXPECT_THROW((void)build_historical_octree(a.historical, a.survey, 0.0), std::invalid_argument);
}

TEST(ScenarioCli, ListGenerateCheckAndUsageErrors) {
  const test::TempDir tmp;
  const auto run = [](std::vector<std::string> args, std::string* out_text = nullptr) {
    std::ostringstream out;
    std::ostringstream err;
    const int rc = run_scenario_cli(args, out, err);
    if (out_text != nullptr) *out_text = out.str() + err.str();
    return rc;
  };
  std::string text;
  EXPECT_EQ(run({"list"}, &text), 0);
  EXPECT_NE(text.find("receding"), std::string::npos);
  const std::string dir = (tmp / "dead").string();
  EXPECT_EQ(run({"generate", "rockfall_dead_end", dir, "--seed", "3"}, &text), 0) << text;
  EXPECT_EQ(load_scenario(dir).seed, 3U);
  EXPECT_EQ(run({"check", dir}, &text), 0) << text;
  EXPECT_NE(text.find("rockfall_dead_end: 1 task(s)"), std::string::npos) << text;
  EXPECT_EQ(run({"generate", "volcano", dir}, &text), 2);
  EXPECT_NE(text.find("name: 'volcano' is not one of nominal, receding"), std::string::npos)
      << text;
  EXPECT_EQ(run({"generate", "nominal", dir, "--seed", "-1"}, &text), 2);
  EXPECT_NE(text.find("--seed: '-1' is not an integer in 0..4294967295"), std::string::npos)
      << text;
  EXPECT_EQ(run({"generate", "nominal", dir, "--seed", "3x"}, &text), 2);
  EXPECT_NE(text.find("--seed: '3x'"), std::string::npos) << text;
  EXPECT_EQ(run({"generate", "nominal", dir, "--bogus"}, &text), 2);
  EXPECT_NE(text.find("unknown option '--bogus'"), std::string::npos) << text;
  EXPECT_EQ(run({"check", (tmp / "none").string()}), 1);
  EXPECT_EQ(run({"check"}), 2);
  EXPECT_EQ(run({}), 2);
}

TEST(ScenarioCli, HelpListsEveryCommandAndOption) {
  std::ostringstream out;
  std::ostringstream err;
  ASSERT_EQ(run_scenario_cli(std::vector<std::string>{"--help"}, out, err), 0) << err.str();
  for (const char* word : {"list", "generate", "check", "--seed", "out-dir", "default: 1",
                           "accepted: one of nominal, receding, rockfall, rockfall_dead_end"}) {
    EXPECT_NE(out.str().find(word), std::string::npos) << word << "\n" << out.str();
  }
}

// `check` reads the historical map whole: a truncated or corrupt .bt fails naming the file.
TEST(ScenarioCli, CheckFailsOnATruncatedOrCorruptMap) {
  const test::TempDir tmp;
  Scenario s = generate_scenario("nominal", 1);
  write_scenario(s, tmp / "ok");
  const auto check = [](const std::filesystem::path& dir, std::string* text) {
    std::ostringstream out;
    std::ostringstream err;
    const int rc = run_scenario_cli(std::vector<std::string>{"check", dir.string()}, out, err);
    *text = out.str() + err.str();
    return rc;
  };
  std::string text;
  ASSERT_EQ(check(tmp / "ok", &text), 0) << text;
  EXPECT_NE(text.find("nodes, read whole"), std::string::npos) << text;
  const std::filesystem::path map = tmp / "ok" / "historical.bt";
  const auto size = std::filesystem::file_size(map);
  const auto mutated = [&](const std::string& name, const std::function<void(std::string&)>& f) {
    std::filesystem::copy(tmp / "ok", tmp / name);
    std::ifstream in(map, std::ios::binary);
    std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    f(bytes);
    std::ofstream(tmp / name / "historical.bt", std::ios::binary | std::ios::trunc) << bytes;
    return tmp / name;
  };
  const auto half = mutated("half", [&](std::string& b) { b.resize(size / 2); });
  EXPECT_EQ(check(half, &text), 1);
  EXPECT_NE(text.find((half / "historical.bt").string() + ": truncated tree data"),
            std::string::npos)
      << text;
  // Cut one byte short of the end: still refused (OctoMap alone would read past the end).
  const auto short_by_one = mutated("short", [&](std::string& b) { b.resize(size - 1); });
  EXPECT_EQ(check(short_by_one, &text), 1);
  EXPECT_NE(text.find("truncated tree data"), std::string::npos) << text;
  // The header only: no tree data at all.
  const auto header_only =
      mutated("header", [&](std::string& b) { b.resize(b.find("data\n") + 5); });
  EXPECT_EQ(check(header_only, &text), 1);
  EXPECT_NE(text.find("truncated tree data"), std::string::npos) << text;
  // A header that announces more nodes than the data holds.
  const auto wrong_size = mutated("size", [&](std::string& b) {
    const auto at = b.find("size ");
    b = b.substr(0, at + 5) + "1" + b.substr(at + 5);
  });
  EXPECT_EQ(check(wrong_size, &text), 1);
  EXPECT_NE(text.find("corrupt tree data"), std::string::npos) << text;
  EXPECT_NE(text.find("the header says 1"), std::string::npos) << text;
  // read_historical_map gives OctoMap's full tree for the intact file.
  EXPECT_GT(read_historical_map(map).tree().size(), 1000U);
  test::expect_invalid([&] { (void)read_historical_map(half / "historical.bt"); }, "historical.bt");
}

// Every robot of a real-geometry scenario starts clear of the rock, 0.8 m over the real floor.
void expect_starts_on_the_floor(const Scenario& s, const World& truth) {
  for (const auto& r : s.robots) {
    EXPECT_FALSE(truth.in_collision(r.start.position, r.limits)) << r.name;
    EXPECT_NEAR(r.start.position.z() - *truth.floor_below(r.start.position), 0.8, 1e-6);
  }
}

// How far behind a point 2 m in front of the ROI (along its normal) the surface of `w` is, m.
double depth(const World& w, const ScenarioTask& t) {
  const core::Vec3 n = t.roi.normal();
  return w.caster().cast(t.roi.centroid() + 2.0 * n, -n, 10.0).value_or(1e9);
}

// The SubT cave tunnel: real tiles joined without gaps, ROIs on its walls, the slab face
// receded 1 m in the true world, files that load back (the data folder is an input).
TEST(SubtCave, TilesJoinRoisLieOnTheWallsAndTheSlabFaceReceded) {
  ADIT_REQUIRE_DATA(tile, "maps/subt_cave/straight.obj");
  const auto data = tile.parent_path().parent_path().parent_path();
  Scenario s = generate_scenario("subt_cave", 1, data);
  ASSERT_EQ(s.tasks.size(), 2U);
  const World truth{s.truth};
  const World history{s.historical};
  expect_starts_on_the_floor(s, truth);
  for (const auto& t : s.tasks) {
    EXPECT_NEAR(depth(history, t), 2.0, 0.05) << t.name;  // on the historical surface
    EXPECT_GT(history.clearance(t.roi.centroid() + 1.0 * t.roi.normal()), 0.5) << t.name;
  }
  EXPECT_NEAR(depth(truth, s.tasks[0]), 2.0, 0.05);  // A-north: unchanged
  EXPECT_NEAR(depth(truth, s.tasks[1]), 3.0, 0.05);  // B-slab: the real wall 1 m behind
  // At both seams every ray across the tunnel (within 70 deg of its cross-section) meets rock
  // within 8 m: no gap where the tiles join.
  for (const auto& [seam, axis] :
       {std::pair{core::Vec3(13.07, 0.0, 1.2), core::Vec3::UnitX()},
        std::pair{core::Vec3(26.13, -13.03, 1.2), core::Vec3::UnitY()}}) {
    const core::Vec3 from = seam + core::Vec3(0, 0, *truth.floor_below(seam));
    for (int i = 0; i < 400; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / 400.0;
      const double phi = i * 2.399963;
      const core::Vec3 dir(std::sqrt(1 - z * z) * std::cos(phi),
                           std::sqrt(1 - z * z) * std::sin(phi), z);
      if (std::abs(dir.dot(axis)) > 0.34) continue;
      EXPECT_TRUE(truth.caster().cast(from, dir, 8.0))
          << seam.transpose() << " along " << dir.transpose();
    }
  }
  const test::TempDir dir;
  write_scenario(s, dir / "subt_cave");
  const Scenario l = load_scenario(dir / "subt_cave");
  EXPECT_EQ(l.truth.triangles, s.truth.triangles);
  EXPECT_EQ(l.tasks[1].roi.vertices(), s.tasks[1].roi.vertices());
  const mapping::OccupancyMap map = read_historical_map(l.historical_map_path);
  EXPECT_TRUE(map.is_free(l.robots[0].start.position));
  EXPECT_TRUE(map.is_occupied(l.tasks[1].roi.centroid() - 0.05 * l.tasks[1].roi.normal()));
  test::expect_invalid([&] { (void)generate_scenario("subt_cave", 1, dir.path()); },
                       "straight.obj");
}

// The Jinchuan scan as splats: ROIs on its walls, the slab face receded 1 m in the true world,
// the start on the real floor, files that load back.
TEST(Jinchuan, RoisLieOnTheScannedWallsAndTheSlabFaceReceded) {
  ADIT_REQUIRE_DATA(scan, "maps/jinchuan_mine/21_all_25_all_downsampled.pcd");
  const auto data = scan.parent_path().parent_path().parent_path();
  Scenario s = generate_scenario("jinchuan", 1, data);
  ASSERT_EQ(s.tasks.size(), 3U);
  const World truth{s.truth};
  const World history{s.historical};
  expect_starts_on_the_floor(s, truth);
  for (const auto& t : s.tasks) {
    EXPECT_NEAR(depth(history, t), 2.0, 0.3) << t.name;  // on the scanned (or slab) surface
    EXPECT_GT(history.clearance(t.roi.centroid() + 1.0 * t.roi.normal()), 0.5) << t.name;
  }
  EXPECT_NEAR(depth(truth, s.tasks[2]), 3.0, 0.3);  // J-slab: the scanned wall 1 m behind
  // Every survey vertex is in free space.
  for (const auto& p : s.survey) EXPECT_GT(truth.clearance(p), 0.5) << p.transpose();
  const test::TempDir dir;
  write_scenario(s, dir / "jinchuan");
  const Scenario l = load_scenario(dir / "jinchuan");
  EXPECT_EQ(l.truth.triangles, s.truth.triangles);
  EXPECT_DOUBLE_EQ(l.sensors.grazing_limit_deg, s.sensors.grazing_limit_deg);
  EXPECT_DOUBLE_EQ(l.sensors.depth_noise_quadratic, 0.0025);
  test::expect_invalid([&] { (void)generate_scenario("jinchuan", 1, dir.path()); },
                       "21_all_25_all_downsampled.pcd");
}

}  // namespace
}  // namespace adit::sim
