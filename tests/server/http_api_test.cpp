// HttpApi: the route table, the one error body, auth, size limits and streamed responses,
// over real HTTP on loopback (cpp-httplib's client).

#include "adit/server/http_api.hpp"

#include "adit/server/json_reader.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <filesystem>
#include <fstream>

namespace adit::server {
namespace {

using nlohmann::json;

class HttpApiTest : public ::testing::Test {
 protected:
  void serve(HttpOptions options = {}) {
    options.port = 0;
    api_ = std::make_unique<HttpApi>(options);
    api_->route(
        "GET", "/api/v1/health",
        [](const ApiRequest&) {
          ApiResponse r;
          r.body = {{"status", "ok"}};
          return r;
        },
        RouteOptions{.upload = false, .open = true});
    api_->route("GET", "/api/v1/things/{id}", [this](const ApiRequest& req) {
      ++calls_;
      ApiResponse r;
      r.body = {{"id", req.id_param("id")}, {"actor", req.actor}};
      if (const auto since = req.time_query("since")) r.body["since"] = *since;
      return r;
    });
    api_->route("POST", "/api/v1/things", [this](const ApiRequest& req) {
      ++calls_;
      const json body = req.json_body();
      const JsonReader reader("");
      const double radius = reader.number(reader.field(body, "$", "radius"), "$.radius");
      if (radius <= 0) throw std::invalid_argument("radius: must be > 0");
      return ApiResponse::created({{"radius", radius}});
    });
    api_->route("DELETE", "/api/v1/things/{id}", [this](const ApiRequest&) {
      ++calls_;
      throw storage::StorageError(storage::StorageErrorKind::kIo, "disk full");
      return ApiResponse::no_content();
    });
    api_->route(
        "POST", "/api/v1/uploads",
        [this](const ApiRequest& req) {
          ++calls_;
          uploaded_ = req.body_file;
          std::ifstream in(req.body_file, std::ios::binary);
          const std::string bytes((std::istreambuf_iterator<char>(in)), {});
          return ApiResponse::created({{"size", bytes.size()}, {"first", bytes.substr(0, 4)}});
        },
        RouteOptions{.upload = true});
    api_->route("GET", "/api/v1/stream", [](const ApiRequest&) {
      ApiResponse r;
      auto n = std::make_shared<int>(0);
      r.stream = [n](std::string& out) {
        out += "data: " + std::to_string((*n)++) + "\n\n";
        return *n < 3;
      };
      return r;
    });
    port_ = api_->start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
  }

  static json body_of(const httplib::Result& r) { return json::parse(r->body); }

  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<httplib::Client> client_;
  int port_{0};
  std::atomic<int> calls_{0};
  std::filesystem::path uploaded_;
};

TEST_F(HttpApiTest, RoutesCaptureTheirPathAndNameTheActor) {
  serve();
  const auto r = client_->Get("/api/v1/things/42?since=2026-12-17T06:00:00Z",
                              httplib::Headers{{"X-Adit-Actor", "alice"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  const json b = body_of(r);
  EXPECT_EQ(b["id"], 42);
  EXPECT_EQ(b["actor"], "alice");
  EXPECT_DOUBLE_EQ(b["since"].get<double>(), 1797487200.0);  // date -u -d 2026-12-17T06:00:00Z +%s
}

TEST_F(HttpApiTest, UnknownPathsAnswer404AndOtherMethods405WithTheErrorBody) {
  serve();
  const auto missing = client_->Get("/api/v1/nothing");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(body_of(missing)["code"], "not_found");
  const auto wrong = client_->Put("/api/v1/things/1", "{}", "application/json");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 405);
  EXPECT_EQ(body_of(wrong)["code"], "method_not_allowed");
  EXPECT_NE(wrong->get_header_value("Allow").find("GET"), std::string::npos);
  EXPECT_EQ(calls_, 0);
}

TEST_F(HttpApiTest, BadInputNamesTheFieldAndIsNotServed) {
  serve();
  const auto id = client_->Get("/api/v1/things/abc");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->status, 400);
  EXPECT_EQ(body_of(id)["field"], "id");

  const auto malformed = client_->Post("/api/v1/things", "{\"radius\": ", "application/json");
  ASSERT_TRUE(malformed);
  EXPECT_EQ(malformed->status, 400);
  EXPECT_EQ(body_of(malformed)["code"], "bad_request");
  EXPECT_EQ(body_of(malformed)["field"], "body");

  const auto missing = client_->Post("/api/v1/things", "{}", "application/json");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 400);
  EXPECT_EQ(body_of(missing)["field"], "radius");

  const auto negative = client_->Post("/api/v1/things", "{\"radius\": -1}", "application/json");
  ASSERT_TRUE(negative);
  EXPECT_EQ(negative->status, 400);
  EXPECT_EQ(body_of(negative)["field"], "radius");

  const auto type = client_->Post("/api/v1/things", "radius=1", "text/plain");
  ASSERT_TRUE(type);
  EXPECT_EQ(type->status, 415);
  EXPECT_EQ(body_of(type)["code"], "unsupported_media_type");

  const auto date = client_->Get("/api/v1/things/1?since=yesterday");
  ASSERT_TRUE(date);
  EXPECT_EQ(date->status, 400);
  EXPECT_EQ(body_of(date)["field"], "since");

  const auto ok = client_->Post("/api/v1/things", "{\"radius\": 2.5}", "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 201);
  EXPECT_EQ(body_of(ok)["radius"], 2.5);
}

TEST_F(HttpApiTest, ADatabaseFailureIsAnInternalErrorNamingIt) {
  serve();
  const auto r = client_->Delete("/api/v1/things/3");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 500);
  EXPECT_EQ(body_of(r)["code"], "internal");
  EXPECT_NE(body_of(r)["message"].get<std::string>().find("disk full"), std::string::npos);
}

TEST_F(HttpApiTest, BodiesOverTheLimitAre413AndNeverReachTheHandler) {
  HttpOptions options;
  options.max_body_bytes = 64;
  options.max_upload_bytes = 4096;
  serve(options);
  const std::string big = "{\"radius\": 1, \"pad\": \"" + std::string(100, 'x') + "\"}";
  const auto r = client_->Post("/api/v1/things", big, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(body_of(r)["code"], "payload_too_large");

  const auto upload =
      client_->Post("/api/v1/uploads", std::string(5000, 'u'), "application/octet-stream");
  ASSERT_TRUE(upload);
  EXPECT_EQ(upload->status, 413);
  EXPECT_EQ(calls_, 0);

  // An upload within its own (larger) limit is streamed to a file, removed afterwards.
  const auto fits =
      client_->Post("/api/v1/uploads", "PCD " + std::string(3000, 'p'), "application/octet-stream");
  ASSERT_TRUE(fits);
  EXPECT_EQ(fits->status, 201);
  EXPECT_EQ(body_of(fits)["size"], 3004);
  EXPECT_EQ(body_of(fits)["first"], "PCD ");
  EXPECT_FALSE(std::filesystem::exists(uploaded_));
}

TEST_F(HttpApiTest, AConfiguredTokenIsRequiredByEveryRouteButTheOpenOnes) {
  HttpOptions options;
  options.token = "s3cret";
  serve(options);
  const auto none = client_->Post("/api/v1/things", "{\"radius\": 1}", "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_EQ(body_of(none)["code"], "unauthorized");
  const auto wrong =
      client_->Post("/api/v1/things", httplib::Headers{{"Authorization", "Bearer nope"}},
                    "{\"radius\": 1}", "application/json");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_EQ(calls_, 0);  // nothing done
  const auto health = client_->Get("/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  const auto right =
      client_->Post("/api/v1/things", httplib::Headers{{"Authorization", "Bearer s3cret"}},
                    "{\"radius\": 1}", "application/json");
  ASSERT_TRUE(right);
  EXPECT_EQ(right->status, 201);
  EXPECT_EQ(calls_, 1);
}

TEST_F(HttpApiTest, ANonLoopbackBindWithoutATokenIsRefused) {
  HttpOptions options;
  options.bind = "0.0.0.0";
  EXPECT_THROW(HttpApi{options}, std::invalid_argument);
  options.bind = "10.1.2.3";
  EXPECT_THROW(HttpApi{options}, std::invalid_argument);
  options.token = "t";
  EXPECT_NO_THROW(options.validate());
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.8.0.2"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_TRUE(is_loopback_address("localhost"));
  EXPECT_FALSE(is_loopback_address("128.0.0.1"));
  EXPECT_FALSE(is_loopback_address("::"));
}

// A second server on a port that one is listening on does not share it (httplib's default
// SO_REUSEPORT would let it bind and split the connections): start() says the port is in use.
TEST_F(HttpApiTest, ASecondServerOnAPortInUseIsRefused) {
  serve();
  HttpOptions options;
  options.port = port_;
  HttpApi second(options);
  try {
    (void)second.start();
    ADD_FAILURE() << "a second server listens on port " << port_;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
  }
  const auto health = client_->Get("/api/v1/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST_F(HttpApiTest, AStreamedResponseArrivesInOrderAndEnds) {
  serve();
  std::string got;
  const auto r = client_->Get("/api/v1/stream", [&](const char* data, std::size_t n) {
    got.append(data, n);
    return true;
  });
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(got, "data: 0\n\ndata: 1\n\ndata: 2\n\n");
}

TEST_F(HttpApiTest, RoutesAreListedAndAddedOnce) {
  serve();
  const auto routes = api_->routes();
  ASSERT_EQ(routes.size(), 6U);
  EXPECT_EQ(routes[1].method, "GET");
  EXPECT_EQ(routes[1].pattern, "/api/v1/things/{id}");
  HttpApi other(HttpOptions{});
  other.route("GET", "/a", [](const ApiRequest&) { return ApiResponse{}; });
  EXPECT_THROW(other.route("GET", "/a", [](const ApiRequest&) { return ApiResponse{}; }),
               std::invalid_argument);
  EXPECT_THROW(other.route("FETCH", "/b", [](const ApiRequest&) { return ApiResponse{}; }),
               std::invalid_argument);
}

}  // namespace
}  // namespace adit::server
