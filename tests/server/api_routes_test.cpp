// The REST API's routes (add_api_routes) over real HTTP on loopback: a real SqliteStore on a
// file, a Site with a synthetic map, a Coordinator over an InMemoryBus. Every endpoint
// answers as server/openapi.yaml says, and every refused request leaves the database as it
// was (a digest of every row of every table, read behind the store).

#include "adit/mapping/map_import.hpp"
#include "adit/server/api_routes.hpp"
#include "adit/server/schedule.hpp"
#include "adit/wire/in_memory_bus.hpp"
#include "db_digest.hpp"
#include "synthetic_maps.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <sqlite3.h>

#include <chrono>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

namespace adit::server {
namespace {

using core::Vec3;
using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kNow = 1'797'487'200.0;  // 2026-12-17T06:00:00Z, the routes' clock

// Two parallel drifts joined at their far end (as in coordinator_test).
mapping::test::Openings u_drifts() {
  return {mapping::Box{Vec3(0, 0, 0), Vec3(30, 4, 3)},
          mapping::Box{Vec3(0, 10, 0), Vec3(30, 14, 3)},
          mapping::Box{Vec3(26, 4, 0), Vec3(30, 10, 3)}};
}

// A 1.5 x 1.5 m ROI on the north wall of drift 1 (y = 4), facing -y, as JSON.
json wall_roi(double x) {
  return json::array({{x + 1.5, 4.0, 0.6}, {x, 4.0, 0.6}, {x, 4.0, 2.0}, {x + 1.5, 4.0, 2.0}});
}

json task_body(const std::string& name, double x) {
  return {
      {"map", "u"},
      {"name", name},
      {"roi", wall_roi(x)},
      {"camera",
       {{"alpha_deg", 60}, {"beta_deg", 45}, {"d_view", 1.2}, {"gamma_h", 0.2}, {"gamma_v", 0.2}}}};
}

struct Reply {
  int status{0};
  json body;
  std::string raw;
  std::string content_type;
};

class ApiRoutesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<storage::SqliteStore>(db_file_);
    const auto cloud = mapping::test::surface_cloud(u_drifts(), 0.1);
    const auto pcd = mapping::write_pcd(cloud, mapping::PcdEncoding::kBinary);
    const fs::path file = dir_ / "u.pcd";
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(pcd.data()), std::streamsize(pcd.size()));
    SiteOptions options;
    options.import_resolution_m = 0.25;
    site_ = std::make_unique<Site>(*store_, options);
    const auto imported = site_->import_map(file, "u", "test");
    ASSERT_TRUE(imported.ok()) << imported.reason;
    log_ = std::make_unique<EventLog>(*store_);
    wire::BusOptions bus;
    bus.name = "server";
    server_bus_ = std::make_unique<wire::InMemoryBus>(net_, bus);
    coordinator_ =
        std::make_unique<Coordinator>(*store_, *server_bus_, *site_, *log_, CoordinatorOptions{});
    fs::create_directories(backup_dir_);
    serve();
  }

  void serve(HttpOptions options = {}) {
    client_.reset();
    api_.reset();
    options.port = 0;
    options.upload_dir = dir_.path();
    api_ = std::make_unique<HttpApi>(options);
    add_api_routes(*api_, ApiContext{*store_, *site_, *coordinator_, *log_, [] { return kNow; },
                                     backup_dir_, nullptr, 4});
    client_ = std::make_unique<httplib::Client>("127.0.0.1", api_->start());
  }

  Reply reply_of(const httplib::Result& r) {
    Reply out;
    if (!r) {
      ADD_FAILURE() << "no HTTP reply: " << httplib::to_string(r.error());
      return out;
    }
    out.status = r->status;
    out.raw = r->body;
    out.content_type = r->get_header_value("Content-Type");
    if (out.content_type.rfind("application/json", 0) == 0 && !r->body.empty()) {
      out.body = json::parse(r->body);
    }
    return out;
  }
  Reply get(const std::string& path, const httplib::Headers& h = {}) {
    return reply_of(client_->Get(path, h));
  }
  Reply post(const std::string& path, const std::string& body,
             const std::string& type = "application/json", const httplib::Headers& h = {}) {
    return reply_of(client_->Post(path, h, body, type));
  }
  Reply post(const std::string& path, const json& body, const httplib::Headers& h = {}) {
    return post(path, body.dump(), "application/json", h);
  }
  Reply put(const std::string& path, const json& body) {
    return reply_of(client_->Put(path, body.dump(), "application/json"));
  }
  Reply patch(const std::string& path, const std::string& body) {
    return reply_of(client_->Patch(path, body, "application/json"));
  }
  Reply del(const std::string& path) { return reply_of(client_->Delete(path)); }

  /// Expects the error body with `code` and `field` (empty: null) at `status`.
  static void expect_error(const Reply& r, int status, const std::string& code,
                           const std::string& field) {
    EXPECT_EQ(r.status, status) << r.raw;
    EXPECT_EQ(r.body.value("code", ""), code) << r.raw;
    if (field.empty()) {
      EXPECT_TRUE(r.body.contains("field") && r.body["field"].is_null()) << r.raw;
    } else {
      EXPECT_EQ(r.body["field"], field) << r.raw;
    }
    EXPECT_FALSE(r.body.value("message", "").empty()) << r.raw;
  }

  std::int64_t add_task(const std::string& name, double x) {
    const Reply r = post("/api/v1/tasks", task_body(name, x));
    EXPECT_EQ(r.status, 201) << r.raw;
    return r.body.value("id", std::int64_t{0});
  }

  std::vector<std::uint8_t> map_bt() const { return site_->current_map("u")->blob().bytes; }

  test::TempDir dir_;
  fs::path db_file_ = dir_ / "site.db";
  fs::path backup_dir_ = dir_ / "backups";
  wire::InMemoryNetwork net_;
  std::unique_ptr<storage::SqliteStore> store_;
  std::unique_ptr<Site> site_;
  std::unique_ptr<EventLog> log_;
  std::unique_ptr<wire::InMemoryBus> server_bus_;
  std::unique_ptr<Coordinator> coordinator_;
  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ApiRoutesTest, HealthNamesVersionAndSchemaWithoutAToken) {
  HttpOptions options;
  options.token = "s3cret";
  serve(options);
  const Reply r = get("/api/v1/health");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body["status"], "ok");
  EXPECT_FALSE(r.body["version"].get<std::string>().empty());
  EXPECT_EQ(r.body["schema_version"], storage::SqliteStore::kSchemaVersion);
}

TEST_F(ApiRoutesTest, MapsAreListedShownAndImportedByUpload) {
  const Reply list = get("/api/v1/maps");
  ASSERT_EQ(list.status, 200) << list.raw;
  ASSERT_EQ(list.body["items"].size(), 1U);
  EXPECT_EQ(list.body["items"][0]["map_id"], "u");
  EXPECT_EQ(list.body["items"][0]["latest"]["version"], 1);
  EXPECT_TRUE(list.body["next"].is_null());

  // The map's own .bt uploaded again: version 2, the change from 1 is stored (none).
  const auto bt = map_bt();
  const Reply up = post("/api/v1/maps?name=u&format=bt", std::string(bt.begin(), bt.end()),
                        "application/octet-stream", {{"X-Adit-Actor", "alice"}});
  ASSERT_EQ(up.status, 201) << up.raw;
  EXPECT_EQ(up.body["map_id"], "u");
  EXPECT_EQ(up.body["version"], 2);
  EXPECT_EQ(up.body["resolution"], 0.25);
  EXPECT_EQ(up.body["size_bytes"], bt.size());
  EXPECT_EQ(up.body["import"]["format"], "bt");
  EXPECT_EQ(store_->latest_map_version("u")->version, 2U);
  // The renamed upload is gone.
  for (const auto& e : fs::directory_iterator(dir_.path())) {
    EXPECT_EQ(e.path().filename().string().rfind("adit-upload-", 0), std::string::npos) << e.path();
  }

  const Reply show = get("/api/v1/maps/u");
  ASSERT_EQ(show.status, 200) << show.raw;
  EXPECT_EQ(show.body["versions_count"], 2);
  EXPECT_EQ(show.body["latest"]["version"], 2);
  const Reply versions = get("/api/v1/maps/u/versions");
  ASSERT_EQ(versions.body["items"].size(), 2U);
  EXPECT_EQ(versions.body["items"][0]["version"], 1);
  const Reply one = get("/api/v1/maps/u/versions/2");
  ASSERT_EQ(one.status, 200) << one.raw;
  EXPECT_EQ(one.body["checksum"], versions.body["items"][1]["checksum"]);
  const Reply change = get("/api/v1/maps/u/changes?from=1&to=2");
  ASSERT_EQ(change.status, 200) << change.raw;
  EXPECT_EQ(change.body["added"], 0);
  EXPECT_EQ(change.body["removed"], 0);
  EXPECT_EQ(change.body["to_version"], 2);

  expect_error(get("/api/v1/maps/u/changes?from=1&to=3"), 404, "not_found", "");
  expect_error(get("/api/v1/maps/u/versions/3"), 404, "not_found", "v");
  expect_error(get("/api/v1/maps/nowhere"), 404, "not_found", "map");
  expect_error(get("/api/v1/maps/nowhere/versions"), 404, "not_found", "map");
  expect_error(get("/api/v1/maps/u/changes?from=2&to=1"), 400, "bad_request", "to");
  expect_error(get("/api/v1/maps/u/changes?to=2"), 400, "bad_request", "from");
  expect_error(get("/api/v1/maps/u/versions/zero"), 400, "bad_request", "v");
}

// The map's cloud written Y up at half scale with a point 5 km away, uploaded with up=y and
// scale=2: the same map as version 1 (no change), the far point dropped and reported.
TEST_F(ApiRoutesTest, UploadTakesUpAxisAndScaleAndReportsDroppedPoints) {
  std::vector<core::Vec3> cloud;
  for (const auto& p : mapping::test::surface_cloud(u_drifts(), 0.1)) {
    const core::Vec3 f = p.cast<float>().cast<double>();  // as u.pcd holds it (float32)
    cloud.emplace_back(f.x() / 2, f.z() / 2, -f.y() / 2);
  }
  cloud.emplace_back(2500.0, 0.0, 0.0);
  const auto ply = mapping::write_ply(cloud, mapping::PlyEncoding::kBinaryLittleEndian);
  const Reply up = post("/api/v1/maps?name=u&format=ply&up=y&scale=2",
                        std::string(ply.begin(), ply.end()), "application/octet-stream");
  ASSERT_EQ(up.status, 201) << up.raw;
  EXPECT_EQ(up.body["version"], 2);
  const json& report = up.body["import"];
  EXPECT_EQ(report["up"], "y");
  EXPECT_EQ(report["scale"], 2.0);
  EXPECT_EQ(report["points_read"], cloud.size());
  EXPECT_EQ(report["points_used"], cloud.size() - 1);
  ASSERT_EQ(report["dropped"].size(), 1U);
  EXPECT_EQ(report["dropped"][0]["count"], 1);
  const Reply change = get("/api/v1/maps/u/changes?from=1&to=2");
  ASSERT_EQ(change.status, 200) << change.raw;
  EXPECT_EQ(change.body["added"], 0);
  EXPECT_EQ(change.body["removed"], 0);
  EXPECT_EQ(store_->latest_map_version("u")->checksum,
            store_->map_versions("u", {0, 10}).items.front().checksum);
}

TEST_F(ApiRoutesTest, ABadUploadIsRefusedNamingWhatIsWrongAndNothingIsStored) {
  const auto before = test::digest(db_file_);
  const std::string junk = "# .PCD v0.7\nFIELDS nonsense\n";
  const Reply bad = post("/api/v1/maps?name=v&format=pcd", junk, "application/octet-stream");
  expect_error(bad, 400, "bad_request", "body");
  EXPECT_NE(bad.body["message"].get<std::string>().find(".pcd"), std::string::npos) << bad.raw;
  expect_error(post("/api/v1/maps?name=v", junk, "application/octet-stream"), 400, "bad_request",
               "format");
  expect_error(post("/api/v1/maps?name=v&format=las", junk, "application/octet-stream"), 400,
               "bad_request", "format");
  expect_error(post("/api/v1/maps?format=pcd", junk, "application/octet-stream"), 400,
               "bad_request", "name");
  expect_error(
      post("/api/v1/maps?name=u/observed/spot/a1&format=pcd", junk, "application/octet-stream"),
      400, "bad_request", "name");
  const Reply up = post("/api/v1/maps?name=v&format=pcd&up=x", junk, "application/octet-stream");
  expect_error(up, 400, "bad_request", "up");
  EXPECT_NE(up.body["message"].get<std::string>().find("accepted: z, y"), std::string::npos);
  const Reply scale =
      post("/api/v1/maps?name=v&format=pcd&scale=furlong", junk, "application/octet-stream");
  expect_error(scale, 400, "bad_request", "scale");
  EXPECT_NE(scale.body["message"].get<std::string>().find("accepted: m, cm, mm"),
            std::string::npos);
  // A file over api.max_upload_bytes never reaches the route.
  HttpOptions small;
  small.max_upload_bytes = 1024;
  serve(small);
  const auto bt = map_bt();
  ASSERT_GT(bt.size(), 1024U);
  expect_error(post("/api/v1/maps?name=v&format=bt", std::string(bt.begin(), bt.end()),
                    "application/octet-stream"),
               413, "payload_too_large", "body");
  EXPECT_EQ(test::digest(db_file_), before);
  EXPECT_FALSE(store_->latest_map_version("v"));
}

TEST_F(ApiRoutesTest, TasksAreCreatedShownEditedPlannedAndSoftDeleted) {
  const Reply created = post("/api/v1/tasks", task_body("north wall", 10.0));
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::int64_t id = created.body["id"];
  EXPECT_EQ(created.body["name"], "north wall");
  EXPECT_EQ(created.body["map_id"], "u");
  EXPECT_EQ(created.body["status"], "active");
  EXPECT_EQ(created.body["roi"].size(), 4U);
  EXPECT_TRUE(created.body["platform"].is_null());
  const std::int64_t other = add_task("further", 18.0);

  const Reply shown = get("/api/v1/tasks/" + std::to_string(id));
  ASSERT_EQ(shown.status, 200);
  EXPECT_EQ(shown.body, created.body);
  const Reply listed = get("/api/v1/tasks?map=u");
  ASSERT_EQ(listed.body["items"].size(), 2U);
  EXPECT_EQ(get("/api/v1/tasks?limit=1").body["items"].size(), 1U);
  expect_error(get("/api/v1/tasks?map=nowhere"), 404, "not_found", "map");
  expect_error(get("/api/v1/tasks?limit=0"), 400, "bad_request", "limit");

  // The plan on the current version, by default for ground (the task allows either).
  const Reply plan = get("/api/v1/tasks/" + std::to_string(id) + "/plan");
  ASSERT_EQ(plan.status, 200) << plan.raw;
  EXPECT_EQ(plan.body["task_id"], id);
  EXPECT_EQ(plan.body["map_version"], 1);
  EXPECT_EQ(plan.body["platform"], "ground");
  ASSERT_FALSE(plan.body["poses"].empty());
  EXPECT_TRUE(plan.body["poses"][0].contains("yaw"));
  const auto stored = site_->view_plan(id, core::PlatformKind::kGround);
  ASSERT_TRUE(stored);
  EXPECT_EQ(plan.body["poses"].size(), stored->size());
  expect_error(get("/api/v1/tasks/" + std::to_string(id) + "/plan?platform=boat"), 400,
               "bad_request", "platform");

  // PUT replaces the definition: a ground-only task, renamed.
  json edit = task_body("north wall, ground", 10.0);
  edit["platform"] = "ground";
  edit["priority"] = 3;
  const Reply edited = put("/api/v1/tasks/" + std::to_string(id), edit);
  ASSERT_EQ(edited.status, 200) << edited.raw;
  EXPECT_EQ(edited.body["name"], "north wall, ground");
  EXPECT_EQ(edited.body["platform"], "ground");
  EXPECT_EQ(edited.body["priority"], 3);
  EXPECT_EQ(store_->task(id)->task.priority, 3);
  expect_error(get("/api/v1/tasks/" + std::to_string(id) + "/plan?platform=aerial"), 404,
               "not_found", "platform");

  EXPECT_EQ(del("/api/v1/tasks/" + std::to_string(id)).status, 204);
  const Reply active = get("/api/v1/tasks");
  ASSERT_EQ(active.body["items"].size(), 1U);
  EXPECT_EQ(active.body["items"][0]["id"], other);
  const Reply all = get("/api/v1/tasks?include_deleted=1");
  ASSERT_EQ(all.body["items"].size(), 2U);
  EXPECT_FALSE(all.body["items"][0]["deleted_s"].is_null());
  EXPECT_FALSE(get("/api/v1/tasks/" + std::to_string(id)).body["deleted_s"].is_null());
  expect_error(del("/api/v1/tasks/" + std::to_string(id)), 404, "not_found", "id");
  expect_error(put("/api/v1/tasks/" + std::to_string(id), edit), 404, "not_found", "id");
  expect_error(get("/api/v1/tasks/" + std::to_string(id) + "/plan"), 404, "not_found", "id");
}

TEST_F(ApiRoutesTest, ABadTaskIsRefusedNamingTheFieldAndNothingIsStored) {
  const std::int64_t id = add_task("kept", 10.0);
  const auto before = test::digest(db_file_);
  const std::string path = "/api/v1/tasks";

  expect_error(post(path, std::string("{\"map\": \"u\", "), "application/json"), 400, "bad_request",
               "body");
  expect_error(post(path, std::string("name=x"), "text/plain"), 415, "unsupported_media_type",
               "Content-Type");
  json unknown = task_body("x", 12.0);
  unknown["colour"] = "red";
  expect_error(post(path, unknown), 400, "bad_request", "colour");
  json collinear = task_body("x", 12.0);
  collinear["roi"] = json::array({{12, 4, 1}, {13, 4, 1}, {14, 4, 1}});
  expect_error(post(path, collinear), 400, "bad_request", "roi");
  json vertex = task_body("x", 12.0);
  vertex["roi"][1] = json::array({12, "four", 1});
  expect_error(post(path, vertex), 400, "bad_request", "roi[1]");
  json empty_name = task_body("", 12.0);
  expect_error(post(path, empty_name), 400, "bad_request", "name");
  json no_map = task_body("x", 12.0);
  no_map.erase("map");
  expect_error(post(path, no_map), 400, "bad_request", "map");
  json threshold = task_body("x", 12.0);
  threshold["deviation_threshold"] = 1.5;
  expect_error(post(path, threshold), 400, "bad_request", "deviation_threshold");
  json camera = task_body("x", 12.0);
  camera["camera"]["alpha_deg"] = -5;
  expect_error(post(path, camera), 400, "bad_request", "camera");
  json platform = task_body("x", 12.0);
  platform["platform"] = "boat";
  expect_error(post(path, platform), 400, "bad_request", "platform");
  json elsewhere = task_body("x", 12.0);
  elsewhere["map"] = "nowhere";
  expect_error(post(path, elsewhere), 404, "not_found", "map");
  // An ROI in the rock between the drifts gets no view pose: a conflict naming the ROI.
  json rock = task_body("x", 12.0);
  rock["roi"] = json::array({{12, 7, 0.6}, {13.5, 7, 0.6}, {13.5, 7, 2.0}, {12, 7, 2.0}});
  expect_error(post(path, rock), 409, "conflict", "roi");

  expect_error(put(path + "/999", task_body("x", 12.0)), 404, "not_found", "id");
  expect_error(put(path + "/" + std::to_string(id), collinear), 400, "bad_request", "roi");
  expect_error(del(path + "/999"), 404, "not_found", "id");
  expect_error(del(path + "/abc"), 400, "bad_request", "id");
  expect_error(get(path + "/999"), 404, "not_found", "id");
  expect_error(patch(path + "/1", "{}"), 405, "method_not_allowed", "");

  // A body over api.max_body_bytes never reaches the route.
  HttpOptions small;
  small.max_body_bytes = 256;
  serve(small);
  json big = task_body(std::string(400, 'x'), 12.0);
  expect_error(post(path, big), 413, "payload_too_large", "body");

  EXPECT_EQ(test::digest(db_file_), before);
}

TEST_F(ApiRoutesTest, ATokenIsNeededByEveryRouteAndAWrongOneChangesNothing) {
  HttpOptions options;
  options.token = "s3cret";
  serve(options);
  const auto before = test::digest(db_file_);
  const std::string body = task_body("x", 12.0).dump();
  expect_error(post("/api/v1/tasks", body), 401, "unauthorized", "Authorization");
  expect_error(post("/api/v1/tasks", body, "application/json", {{"Authorization", "Bearer no"}}),
               401, "unauthorized", "Authorization");
  expect_error(get("/api/v1/maps"), 401, "unauthorized", "Authorization");
  expect_error(post("/api/v1/backup", std::string(), "application/json"), 401, "unauthorized",
               "Authorization");
  EXPECT_EQ(test::digest(db_file_), before);
  const Reply ok =
      post("/api/v1/tasks", body, "application/json", {{"Authorization", "Bearer s3cret"}});
  EXPECT_EQ(ok.status, 201) << ok.raw;
  // A bind beyond loopback without a token is refused before any route is added.
  HttpOptions open;
  open.bind = "0.0.0.0";
  EXPECT_THROW(HttpApi{open}, std::invalid_argument);
}

// A robot's agent on the bus: announces itself and sends states; records commands.
class Agent {
 public:
  Agent(wire::InMemoryNetwork& net, const std::string& id) : id_(id) {
    wire::BusOptions o;
    o.name = id;
    bus_ = std::make_unique<wire::InMemoryBus>(net, o);
    sub_ = bus_->subscribe_command([this](const core::Command& c) {
      const std::lock_guard lock(mutex_);
      if (c.robot_id == id_) commands_.push_back(c);
    });
    bus_->publish(core::RobotInfo{id_, core::PlatformLimits::quadruped(), "lidar", "test"});
  }
  void state() {
    core::RobotState s;
    s.robot_id = id_;
    s.pose.position = Vec3(2.0, 2.0, 0.9);
    s.battery = 0.75;
    s.stamp_s = ++stamp_;
    bus_->publish(s);
  }
  std::vector<core::Command> commands() const {
    const std::lock_guard lock(mutex_);
    return commands_;
  }

 private:
  std::string id_;
  double stamp_{0.0};
  mutable std::mutex mutex_;
  std::vector<core::Command> commands_;
  std::unique_ptr<wire::InMemoryBus> bus_;
  wire::Subscription sub_;  // last: ended first
};

TEST_F(ApiRoutesTest, RobotsShowTheStoredRecordWithTheFleetAndTakeCommands) {
  Agent spot(net_, "spot");
  double t = kNow;
  // Until the coordinator has heard the robot (the bus delivers on its own thread).
  const auto present = [&] {
    for (const auto& r : coordinator_->fleet_snapshot()) {
      if (r.robot_id == "spot" && r.present) return true;
    }
    return false;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!(present() && store_->robot("spot")) && std::chrono::steady_clock::now() < deadline) {
    spot.state();
    coordinator_->step(t += 0.5);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(present());

  const Reply list = get("/api/v1/robots");
  ASSERT_EQ(list.status, 200) << list.raw;
  ASSERT_EQ(list.body["items"].size(), 1U);
  const json& r = list.body["items"][0];
  EXPECT_EQ(r["robot_id"], "spot");
  EXPECT_EQ(r["platform"], "ground");
  EXPECT_EQ(r["present"], true);
  EXPECT_EQ(r["battery"], 0.75);
  EXPECT_EQ(r["sensors"], "lidar");
  EXPECT_FALSE(r["first_seen_s"].is_null());
  const Reply one = get("/api/v1/robots/spot");
  ASSERT_EQ(one.status, 200);
  EXPECT_EQ(one.body["robot_id"], "spot");
  expect_error(get("/api/v1/robots/ghost"), 404, "not_found", "id");

  const auto before = test::digest(db_file_);
  expect_error(post("/api/v1/robots/spot/commands", json{{"kind", "fly"}}), 400, "bad_request",
               "kind");
  expect_error(post("/api/v1/robots/spot/commands", json{{"kind", "pause"}, {"now", true}}), 400,
               "bad_request", "now");
  expect_error(post("/api/v1/robots/spot/commands", json::object()), 400, "bad_request", "kind");
  expect_error(post("/api/v1/robots/ghost/commands", json{{"kind", "pause"}}), 404, "not_found",
               "id");
  EXPECT_EQ(test::digest(db_file_), before);
  EXPECT_TRUE(spot.commands().empty());

  const Reply sent = post("/api/v1/robots/spot/commands", json{{"kind", "pause"}});
  ASSERT_EQ(sent.status, 202) << sent.raw;
  const std::uint64_t command_id = sent.body["command_id"];
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (spot.commands().empty() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(spot.commands().size(), 1U);
  EXPECT_EQ(spot.commands()[0].kind, core::CommandKind::kPause);
  EXPECT_EQ(spot.commands()[0].command_id, command_id);
}

TEST_F(ApiRoutesTest, MissionsStartShowTheirLiveStateAndCancel) {
  const std::int64_t a = add_task("a", 10.0);
  add_task("b", 18.0);
  const Reply started =
      post("/api/v1/missions", json{{"name", "morning"}, {"map", "u"}, {"tasks", {a}}},
           {{"X-Adit-Actor", "alice"}});
  ASSERT_EQ(started.status, 201) << started.raw;
  const std::int64_t id = started.body["id"];
  EXPECT_EQ(started.body["name"], "morning");
  EXPECT_EQ(started.body["task_ids"], json::array({a}));
  EXPECT_EQ(started.body["requested_by"], "alice");
  EXPECT_EQ(started.body["status"], "running");

  const Reply shown = get("/api/v1/missions/" + std::to_string(id));
  ASSERT_EQ(shown.status, 200) << shown.raw;
  EXPECT_TRUE(shown.body["assignments"].is_array());
  ASSERT_FALSE(shown.body["live"].is_null()) << shown.raw;
  EXPECT_EQ(shown.body["live"]["tasks"].size(), 1U);
  EXPECT_EQ(shown.body["live"]["tasks"][0]["task_id"], a);

  // Every task of the map when none is named.
  const Reply whole = post("/api/v1/missions", json{{"map", "u"}});
  ASSERT_EQ(whole.status, 201) << whole.raw;
  EXPECT_EQ(whole.body["task_ids"].size(), 2U);

  EXPECT_EQ(get("/api/v1/missions").body["items"].size(), 2U);
  EXPECT_EQ(get("/api/v1/missions?status=running").body["items"].size(), 2U);
  EXPECT_EQ(get("/api/v1/missions?status=completed").body["items"].size(), 0U);
  EXPECT_EQ(get("/api/v1/missions?until=2000-01-01T00:00:00Z").body["items"].size(), 0U);
  expect_error(get("/api/v1/missions?status=sleeping"), 400, "bad_request", "status");
  expect_error(get("/api/v1/missions?since=20&until=10"), 400, "bad_request", "until");

  const auto before = test::digest(db_file_);
  expect_error(post("/api/v1/missions", json{{"map", "nowhere"}}), 404, "not_found", "map");
  expect_error(post("/api/v1/missions", json{{"map", "u"}, {"tasks", {999}}}), 404, "not_found",
               "tasks");
  expect_error(post("/api/v1/missions", json{{"map", "u"}, {"tasks", "all"}}), 400, "bad_request",
               "tasks");
  expect_error(post("/api/v1/missions", json{{"map", "u"}, {"tasks", {0}}}), 400, "bad_request",
               "tasks[0]");
  expect_error(post("/api/v1/missions", json{{"tasks", {a}}}), 400, "bad_request", "map");
  expect_error(post("/api/v1/missions", json{{"map", "u"}, {"when", "now"}}), 400, "bad_request",
               "when");
  expect_error(post("/api/v1/missions/999/cancel", std::string(), "application/json"), 404,
               "not_found", "id");
  expect_error(get("/api/v1/missions/999"), 404, "not_found", "id");
  EXPECT_EQ(test::digest(db_file_), before);

  const Reply cancelled =
      post("/api/v1/missions/" + std::to_string(id) + "/cancel", std::string(), "application/json");
  ASSERT_EQ(cancelled.status, 200) << cancelled.raw;
  EXPECT_EQ(cancelled.body["status"], "aborted");
  EXPECT_EQ(store_->mission(id)->status, storage::MissionStatus::kAborted);
  EXPECT_TRUE(get("/api/v1/missions/" + std::to_string(id)).body["live"].is_null());
  expect_error(
      post("/api/v1/missions/" + std::to_string(id) + "/cancel", std::string(), "application/json"),
      409, "conflict", "id");
  EXPECT_EQ(get("/api/v1/missions?status=aborted").body["items"].size(), 1U);
}

TEST_F(ApiRoutesTest, AMissionsReportIsOneHtmlPageAndAnUnknownMissionIs404) {
  const std::int64_t a = add_task("north <wall>", 10.0);
  const Reply started = post("/api/v1/missions", json{{"map", "u"}, {"tasks", {a}}});
  ASSERT_EQ(started.status, 201) << started.raw;
  const std::string id = std::to_string(started.body["id"].get<std::int64_t>());
  const Reply report = get("/api/v1/missions/" + id + "/report");
  ASSERT_EQ(report.status, 200) << report.raw;
  EXPECT_EQ(report.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(report.raw.rfind("<!DOCTYPE html>", 0), 0U);
  EXPECT_NE(report.raw.find("data-task=\"" + std::to_string(a) + "\""), std::string::npos);
  EXPECT_NE(report.raw.find("north &lt;wall&gt;"), std::string::npos);
  expect_error(get("/api/v1/missions/999/report"), 404, "not_found", "id");
  expect_error(get("/api/v1/missions/x/report"), 400, "bad_request", "id");
}

TEST_F(ApiRoutesTest, SchedulesAreCreatedEnabledAndDeleted) {
  const std::int64_t a = add_task("a", 10.0);
  const Reply created = post("/api/v1/schedules",
                             json{{"name", "daily"}, {"every", "Every day at 6:30"}, {"map", "u"}});
  ASSERT_EQ(created.status, 201) << created.raw;
  const std::int64_t id = created.body["id"];
  EXPECT_EQ(created.body["spec"], "every day at 06:30");
  EXPECT_EQ(created.body["enabled"], true);
  EXPECT_EQ(created.body["next_due_s"], Recurrence::parse("every day at 06:30").first_due(kNow));
  EXPECT_EQ(created.body["next_due_s"], kNow + 30 * 60);
  const Reply hourly =
      post("/api/v1/schedules",
           json{{"name", "hourly"}, {"every", "every 2 h"}, {"map", "u"}, {"tasks", {a}}});
  ASSERT_EQ(hourly.status, 201) << hourly.raw;
  EXPECT_EQ(hourly.body["task_ids"], json::array({a}));
  EXPECT_EQ(hourly.body["next_due_s"], kNow);

  const auto before = test::digest(db_file_);
  expect_error(post("/api/v1/schedules", json{{"name", "x"}, {"every", "sometimes"}, {"map", "u"}}),
               400, "bad_request", "every");
  expect_error(post("/api/v1/schedules", json{{"name", ""}, {"every", "every 2 h"}, {"map", "u"}}),
               400, "bad_request", "name");
  expect_error(
      post("/api/v1/schedules", json{{"name", "x"}, {"every", "every 2 h"}, {"map", "nowhere"}}),
      404, "not_found", "map");
  expect_error(post("/api/v1/schedules",
                    json{{"name", "x"}, {"every", "every 2 h"}, {"map", "u"}, {"tasks", {999}}}),
               404, "not_found", "tasks");
  expect_error(patch("/api/v1/schedules/" + std::to_string(id), R"({"enabled": "no"})"), 400,
               "bad_request", "enabled");
  expect_error(patch("/api/v1/schedules/" + std::to_string(id), R"({"spec": "every 1 h"})"), 400,
               "bad_request", "spec");
  expect_error(patch("/api/v1/schedules/999", R"({"enabled": false})"), 404, "not_found", "id");
  expect_error(del("/api/v1/schedules/999"), 404, "not_found", "id");
  EXPECT_EQ(test::digest(db_file_), before);

  const Reply disabled = patch("/api/v1/schedules/" + std::to_string(id), R"({"enabled": false})");
  ASSERT_EQ(disabled.status, 200) << disabled.raw;
  EXPECT_EQ(disabled.body["enabled"], false);
  EXPECT_FALSE(store_->schedule(id)->enabled);
  EXPECT_EQ(get("/api/v1/schedules/" + std::to_string(id)).body["enabled"], false);
  EXPECT_EQ(del("/api/v1/schedules/" + std::to_string(id)).status, 204);
  EXPECT_EQ(get("/api/v1/schedules").body["items"].size(), 1U);
  EXPECT_EQ(get("/api/v1/schedules?include_deleted=true").body["items"].size(), 2U);
}

TEST_F(ApiRoutesTest, TheAuditLogIsListedByTime) {
  add_task("a", 10.0);
  const Reply all = get("/api/v1/events/log");
  ASSERT_EQ(all.status, 200) << all.raw;
  ASSERT_FALSE(all.body["items"].empty());
  bool imported = false;
  for (const json& e : all.body["items"]) imported |= e["action"] == "map.version";
  EXPECT_TRUE(imported) << all.raw;
  EXPECT_TRUE(get("/api/v1/events/log?since=2999-01-01T00:00:00Z").body["items"].empty());
  EXPECT_EQ(get("/api/v1/events/log?limit=1").body["items"].size(), 1U);
  expect_error(get("/api/v1/events/log?since=yesterday"), 400, "bad_request", "since");
}

TEST_F(ApiRoutesTest, ABackupIsAConsistentCopyOfTheDatabaseRemovedOnceSent) {
  add_task("a", 10.0);
  const auto r = client_->Post("/api/v1/backup", std::string(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/vnd.sqlite3");
  const fs::path copy = dir_ / "copy.sqlite3";
  std::ofstream(copy, std::ios::binary).write(r->body.data(), std::streamsize(r->body.size()));
  {
    storage::SqliteStore restored(copy);
    EXPECT_EQ(restored.integrity_check(), "ok");
    ASSERT_TRUE(restored.latest_map_version("u"));
    EXPECT_EQ(restored.tasks({}).items.size(), 1U);
  }
  // The server's copy is removed once sent (after the response: wait for it).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::is_empty(backup_dir_) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(fs::is_empty(backup_dir_));
}

TEST_F(ApiRoutesTest, ASiteFolderOnTheServerIsImported) {
  const fs::path site = dir_ / "site";
  fs::create_directories(site);
  const auto bt = map_bt();
  std::ofstream(site / "v.bt", std::ios::binary)
      .write(reinterpret_cast<const char*>(bt.data()), std::streamsize(bt.size()));
  json task = task_body("t", 10.0);
  task.erase("map");
  const json doc = {{"format", "adit-site"},
                    {"version", 1},
                    {"maps", {{{"id", "v"}, {"file", "v.bt"}, {"tasks", {task}}}}}};

  // Refused whole first: nothing stored.
  const auto before = test::digest(db_file_);
  std::ofstream(site / "site.json")
      << R"({"format": "adit-site", "version": 1, "maps": [{"id": 3}]})";
  expect_error(post("/api/v1/sites", json{{"dir", site.string()}}), 400, "bad_request", "dir");
  expect_error(post("/api/v1/sites", json{{"dir", "relative/site"}}), 400, "bad_request", "dir");
  expect_error(post("/api/v1/sites", json{{"dir", (dir_ / "none").string()}}), 400, "bad_request",
               "dir");
  expect_error(post("/api/v1/sites", json{{"folder", site.string()}}), 400, "bad_request",
               "folder");
  EXPECT_EQ(test::digest(db_file_), before);

  std::ofstream(site / "site.json") << doc.dump();
  const Reply r = post("/api/v1/sites", json{{"dir", site.string()}});
  ASSERT_EQ(r.status, 201) << r.raw;
  ASSERT_EQ(r.body["maps"].size(), 1U);
  EXPECT_EQ(r.body["maps"][0]["map_id"], "v");
  ASSERT_EQ(r.body["task_ids"].size(), 1U);
  EXPECT_EQ(get("/api/v1/tasks?map=v").body["items"].size(), 1U);
}

}  // namespace
}  // namespace adit::server
