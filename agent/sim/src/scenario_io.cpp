#include "adit/sim/scenario.hpp"

#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace adit::sim {
namespace internal {
namespace {

using nlohmann::json;

constexpr const char* kManifest = "scenario.json";
constexpr const char* kFormat = "adit-scenario";
constexpr int kVersion = 1;
constexpr const char* kHistoricalMesh = "historical.obj";
constexpr const char* kTrueMesh = "true.obj";
constexpr const char* kHistoricalMap = "historical.bt";

json to_json(const core::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json to_json(const core::Path& path) {
  json a = json::array();
  for (const auto& p : path) a.push_back(to_json(p));
  return a;
}

json to_json(const core::PlatformLimits& l) {
  return {{"kind", std::string(core::to_string(l.kind))},
          {"camera_z_min", l.camera_z_min},
          {"camera_z_max", l.camera_z_max},
          {"max_speed", l.max_speed},
          {"max_accel", l.max_accel},
          {"max_yaw_rate", l.max_yaw_rate},
          {"radius", l.radius},
          {"height", l.height}};
}

json manifest(const Scenario& s) {
  json tasks = json::array();
  for (const auto& t : s.tasks) {
    tasks.push_back({{"name", t.name},
                     {"platform", std::string(core::to_string(t.platform))},
                     {"expected", std::string(core::to_string(t.expected))},
                     {"roi", to_json(t.roi.vertices())},
                     {"camera",
                      {{"alpha_deg", t.camera.alpha_deg()},
                       {"beta_deg", t.camera.beta_deg()},
                       {"d_view", t.camera.d_view()},
                       {"gamma_h", t.camera.gamma_h()},
                       {"gamma_v", t.camera.gamma_v()}}}});
  }
  json robots = json::array();
  for (const auto& r : s.robots) {
    robots.push_back({{"name", r.name},
                      {"start", {{"position", to_json(r.start.position)}, {"yaw", r.start.yaw}}},
                      {"limits", to_json(r.limits)}});
  }
  return {{"format", kFormat},
          {"version", kVersion},
          {"name", s.name},
          {"description", s.description},
          {"seed", s.seed},
          {"historical_mesh", kHistoricalMesh},
          {"true_mesh", kTrueMesh},
          {"historical_map",
           {{"file", kHistoricalMap}, {"format", "octomap-bt"}, {"resolution", s.map_resolution}}},
          {"survey", to_json(s.survey)},
          {"sensors",
           {{"depth_noise_quadratic", s.sensors.depth_noise_quadratic},
            {"grazing_limit_deg", s.sensors.grazing_limit_deg},
            {"dark_fraction", s.sensors.dark_fraction}}},
          {"tasks", tasks},
          {"robots", robots}};
}

// The scenario as a site for adit-server (server/README.md, "Site folders"): one map, its
// tasks with the platform each was made for.
json site(const Scenario& s) {
  json tasks = json::array();
  for (const auto& t : s.tasks) {
    tasks.push_back({{"name", t.name},
                     {"platform", std::string(core::to_string(t.platform))},
                     {"priority", 0},
                     {"roi", to_json(t.roi.vertices())},
                     {"camera",
                      {{"alpha_deg", t.camera.alpha_deg()},
                       {"beta_deg", t.camera.beta_deg()},
                       {"d_view", t.camera.d_view()},
                       {"gamma_h", t.camera.gamma_h()},
                       {"gamma_v", t.camera.gamma_v()}}}});
  }
  return {{"format", "adit-site"},
          {"version", 1},
          {"maps", json::array({{{"id", s.name}, {"file", kHistoricalMap}, {"tasks", tasks}}})}};
}

// Typed access to the manifest: every failure names the file and the JSON path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& why) const {
    throw std::invalid_argument(file_ + ": " + path + ": " + why);
  }
  const json& field(const json& object, const std::string& path, const char* key) const {
    if (!object.is_object()) fail(path, "expected an object");
    const auto it = object.find(key);
    if (it == object.end()) fail(path + "." + key, "missing");
    return *it;
  }
  double number(const json& object, const std::string& path, const char* key) const {
    const json& v = field(object, path, key);
    if (!v.is_number()) fail(path + "." + key, "expected a number, got " + v.dump());
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path + "." + key, "expected a finite number");
    return d;
  }
  std::string text(const json& object, const std::string& path, const char* key) const {
    const json& v = field(object, path, key);
    if (!v.is_string()) fail(path + "." + key, "expected a string, got " + v.dump());
    return v.get<std::string>();
  }
  const json& array(const json& object, const std::string& path, const char* key) const {
    const json& v = field(object, path, key);
    if (!v.is_array()) fail(path + "." + key, "expected an array");
    return v;
  }
  core::Vec3 vec3(const json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number()) {
      fail(path, "expected [x, y, z] (three numbers), got " + v.dump());
    }
    const core::Vec3 p(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    if (!p.allFinite()) fail(path, "expected finite coordinates");
    return p;
  }
  std::vector<core::Vec3> points(const json& object, const std::string& path,
                                 const char* key) const {
    const json& a = array(object, path, key);
    std::vector<core::Vec3> out;
    for (std::size_t i = 0; i < a.size(); ++i) {
      out.push_back(vec3(a[i], path + "." + key + "[" + std::to_string(i) + "]"));
    }
    return out;
  }
  // Runs `make`, prefixing any std::invalid_argument it throws with the file and path.
  template <typename F>
  auto checked(const std::string& path, F&& make) const {
    try {
      return make();
    } catch (const std::invalid_argument& e) {
      fail(path, e.what());
    }
  }

 private:
  std::string file_;
};

core::ResultStatus result_status_from_string(const Reader& r, const std::string& path,
                                             const std::string& name) {
  for (const auto s : {core::ResultStatus::kCompleted, core::ResultStatus::kUnreachable}) {
    if (name == core::to_string(s)) return s;
  }
  r.fail(path, "unknown expected result '" + name + "'; accepted: completed, unreachable");
}

core::PlatformLimits limits_from_json(const Reader& r, const json& j, const std::string& path) {
  core::PlatformLimits l;
  l.kind = r.checked(path + ".kind",
                     [&] { return core::platform_kind_from_string(r.text(j, path, "kind")); });
  l.camera_z_min = r.number(j, path, "camera_z_min");
  l.camera_z_max = r.number(j, path, "camera_z_max");
  l.max_speed = r.number(j, path, "max_speed");
  l.max_accel = r.number(j, path, "max_accel");
  l.max_yaw_rate = r.number(j, path, "max_yaw_rate");
  l.radius = r.number(j, path, "radius");
  l.height = r.number(j, path, "height");
  r.checked(path, [&] {
    l.validate();
    return 0;
  });
  return l;
}

TriangleMesh load_mesh(const Reader& r, const std::filesystem::path& dir, const json& j,
                       const char* key) {
  const std::filesystem::path file = dir / r.text(j, "$", key);
  if (!std::filesystem::is_regular_file(file)) {
    r.fail(std::string("$.") + key, "mesh file " + file.string() + " does not exist");
  }
  TriangleMesh mesh = read_obj(file);
  mesh.validate(file.string());
  return mesh;
}

}  // namespace
}  // namespace internal

mapping::OccupancyMap read_historical_map(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument(name + ": cannot be read");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  if (in.bad()) throw std::invalid_argument(name + ": read error");
  return mapping::OccupancyMap::from_bytes(bytes, mapping::MapFormat::kBt, name);
}

void write_scenario(Scenario& scenario, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  write_obj(scenario.historical, dir / internal::kHistoricalMesh);
  write_obj(scenario.truth, dir / internal::kTrueMesh);
  const auto tree =
      build_historical_octree(scenario.historical, scenario.survey, scenario.map_resolution);
  const std::filesystem::path map_path = dir / internal::kHistoricalMap;
  if (!tree->writeBinary(map_path.string())) {
    throw std::runtime_error("cannot write OctoMap file " + map_path.string());
  }
  std::ofstream out(dir / internal::kManifest);
  out << internal::manifest(scenario).dump(2) << '\n';
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + (dir / internal::kManifest).string());
  write_site_json(scenario, dir);
  scenario.historical_map_path = map_path;
}

void write_site_json(const Scenario& scenario, const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "site.json";
  std::ofstream out(file);
  out << internal::site(scenario).dump(2) << '\n';
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

Scenario load_scenario(const std::filesystem::path& dir) {
  using internal::json;
  const std::filesystem::path manifest_path = dir / internal::kManifest;
  const internal::Reader r(manifest_path.string());
  std::ifstream in(manifest_path);
  if (!in) {
    throw std::invalid_argument(manifest_path.string() +
                                ": cannot be read (a scenario folder holds scenario.json)");
  }
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    r.fail("$", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) r.fail("$", "expected an object");
  if (r.text(j, "$", "format") != internal::kFormat) {
    r.fail("$.format", std::string("expected \"") + internal::kFormat + "\"");
  }
  if (const json& v = r.field(j, "$", "version"); !v.is_number_integer() || v.get<int>() != 1) {
    r.fail("$.version", "unsupported version " + v.dump() + "; accepted: 1");
  }
  Scenario s;
  s.name = r.text(j, "$", "name");
  s.description = r.text(j, "$", "description");
  if (const json& seed = r.field(j, "$", "seed"); seed.is_number_unsigned()) {
    s.seed = seed.get<std::uint64_t>();
  } else {
    r.fail("$.seed", "expected a non-negative integer, got " + seed.dump());
  }
  const json& map = r.field(j, "$", "historical_map");
  if (r.text(map, "$.historical_map", "format") != "octomap-bt") {
    r.fail("$.historical_map.format", "accepted: \"octomap-bt\"");
  }
  s.map_resolution = r.number(map, "$.historical_map", "resolution");
  if (!(s.map_resolution > 0.0)) r.fail("$.historical_map.resolution", "must be > 0 m");
  s.historical_map_path = dir / r.text(map, "$.historical_map", "file");
  {
    std::ifstream bt(s.historical_map_path, std::ios::binary);
    std::string header;
    if (!bt || !std::getline(bt, header) || header.rfind("# Octomap OcTree binary file", 0) != 0) {
      r.fail("$.historical_map.file",
             s.historical_map_path.string() + " is missing or not an OctoMap binary (.bt) file");
    }
  }
  s.survey = r.points(j, "$", "survey");
  if (s.survey.empty()) r.fail("$.survey", "expected at least one point");
  if (const auto it = j.find("sensors"); it != j.end()) {  // optional: absent = clean camera
    s.sensors.depth_noise_quadratic = r.number(*it, "$.sensors", "depth_noise_quadratic");
    s.sensors.grazing_limit_deg = r.number(*it, "$.sensors", "grazing_limit_deg");
    s.sensors.dark_fraction = r.number(*it, "$.sensors", "dark_fraction");
    r.checked("$.sensors", [&] {
      DepthCameraConfig camera;
      s.sensors.apply(camera);
      camera.validate();
      return 0;
    });
  }

  const json& tasks = r.array(j, "$", "tasks");
  if (tasks.empty()) r.fail("$.tasks", "expected at least one task");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::string path = "$.tasks[" + std::to_string(i) + "]";
    const json& t = tasks[i];
    const json& cam = r.field(t, path, "camera");
    const std::string cam_path = path + ".camera";
    ScenarioTask task{
        r.text(t, path, "name"),
        r.checked(path + ".roi", [&] { return core::Polygon(r.points(t, path, "roi")); }),
        r.checked(cam_path,
                  [&] {
                    return core::CameraModel(
                        r.number(cam, cam_path, "alpha_deg"), r.number(cam, cam_path, "beta_deg"),
                        r.number(cam, cam_path, "d_view"), r.number(cam, cam_path, "gamma_h"),
                        r.number(cam, cam_path, "gamma_v"));
                  }),
        r.checked(path + ".platform",
                  [&] { return core::platform_kind_from_string(r.text(t, path, "platform")); }),
        internal::result_status_from_string(r, path + ".expected", r.text(t, path, "expected"))};
    s.tasks.push_back(std::move(task));
  }
  const json& robots = r.array(j, "$", "robots");
  if (robots.empty()) r.fail("$.robots", "expected at least one robot");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string path = "$.robots[" + std::to_string(i) + "]";
    const json& start = r.field(robots[i], path, "start");
    ScenarioRobot robot{
        r.text(robots[i], path, "name"),
        internal::limits_from_json(r, r.field(robots[i], path, "limits"), path + ".limits"),
        core::ViewPose{
            r.vec3(r.field(start, path + ".start", "position"), path + ".start.position"),
            r.number(start, path + ".start", "yaw")}};
    s.robots.push_back(std::move(robot));
  }
  s.historical = internal::load_mesh(r, dir, j, "historical_mesh");
  s.truth = internal::load_mesh(r, dir, j, "true_mesh");
  return s;
}

}  // namespace adit::sim
