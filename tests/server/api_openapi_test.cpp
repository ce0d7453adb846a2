// server/openapi.yaml against the route table: every route add_api_routes serves is in the
// document with its method, every operation of the document is served (but those marked
// `x-adit-later: true`, which must not be yet), every $ref resolves, every path capture is
// declared, every operation answers a success and (but the open ones) 401. Read with
// yaml-cpp, a real YAML parser.

#include "adit/server/api_routes.hpp"
#include "adit/server/event_hub.hpp"
#include "adit/wire/in_memory_bus.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <functional>
#include <regex>
#include <set>
#include <string>
#include <utility>

namespace adit::server {
namespace {

using Operation = std::pair<std::string, std::string>;  // METHOD, path with "{}" captures

constexpr std::array<const char*, 5> kMethods{"get", "post", "put", "patch", "delete"};

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

// "/api/v1/tasks/{id}" -> "/api/v1/tasks/{}": captures match whatever they are named.
std::string shape(const std::string& pattern) {
  return std::regex_replace(pattern, std::regex(R"(\{[^}/]+\})"), "{}");
}

std::vector<std::string> captures(const std::string& pattern) {
  std::vector<std::string> out;
  const std::regex capture(R"(\{([^}/]+)\})");
  for (auto it = std::sregex_iterator(pattern.begin(), pattern.end(), capture);
       it != std::sregex_iterator(); ++it) {
    out.push_back((*it)[1]);
  }
  return out;
}

class OpenApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    doc_ = YAML::LoadFile(ADIT_OPENAPI_FILE);
    storage::StoreOptions options;
    options.path = ":memory:";
    store_ = std::make_unique<storage::SqliteStore>(options);
    site_ = std::make_unique<Site>(*store_, SiteOptions{});
    log_ = std::make_unique<EventLog>(*store_);
    coordinator_ =
        std::make_unique<Coordinator>(*store_, bus_, *site_, *log_, CoordinatorOptions{});
    api_ = std::make_unique<HttpApi>(HttpOptions{});
    add_api_routes(*api_, ApiContext{*store_, *site_, *coordinator_, *log_, [] { return 0.0; },
                                     std::filesystem::temp_directory_path(), &hub_, 4});
  }

  // The node a local $ref ("#/components/schemas/Task") names; null when none.
  YAML::Node resolve(const std::string& ref) const {
    if (ref.rfind("#/", 0) != 0) return YAML::Node();
    return descend(doc_, ref, 2);
  }
  // (Recursive: assigning a YAML::Node would overwrite the node it refers to.)
  static YAML::Node descend(const YAML::Node& node, const std::string& ref, std::size_t at) {
    if (at > ref.size()) return node;
    const std::size_t slash = std::min(ref.find('/', at), ref.size());
    const std::string key = ref.substr(at, slash - at);
    if (!node.IsMap() || !node[key]) return YAML::Node();
    return descend(node[key], ref, slash + 1);
  }

  // A parameter, through its $ref.
  YAML::Node parameter(const YAML::Node& p) const {
    return p["$ref"] ? resolve(p["$ref"].as<std::string>()) : p;
  }

  YAML::Node doc_;
  wire::InMemoryBus bus_;
  std::unique_ptr<storage::SqliteStore> store_;
  std::unique_ptr<Site> site_;
  std::unique_ptr<EventLog> log_;
  std::unique_ptr<Coordinator> coordinator_;
  EventHub hub_;
  std::unique_ptr<HttpApi> api_;
};

TEST_F(OpenApiTest, TheDocumentIsOpenApi303WithBearerAuth) {
  EXPECT_EQ(doc_["openapi"].as<std::string>(), "3.0.3");
  ASSERT_TRUE(doc_["components"]["securitySchemes"]["bearer"]);
  EXPECT_EQ(doc_["components"]["securitySchemes"]["bearer"]["type"].as<std::string>(), "http");
  EXPECT_EQ(doc_["components"]["securitySchemes"]["bearer"]["scheme"].as<std::string>(), "bearer");
  ASSERT_TRUE(doc_["security"].IsSequence());
  EXPECT_TRUE(doc_["security"][0]["bearer"]);
  // Only the health check is open.
  const YAML::Node health = doc_["paths"]["/api/v1/health"]["get"];
  ASSERT_TRUE(health);
  EXPECT_TRUE(health["security"].IsSequence() && health["security"].size() == 0);
  for (const auto& schema : {"Error", "ListEnvelope"}) {
    EXPECT_TRUE(doc_["components"]["schemas"][schema]) << schema;
  }
  const YAML::Node error = doc_["components"]["schemas"]["Error"]["required"];
  ASSERT_TRUE(error.IsSequence());
  EXPECT_EQ(error.size(), 3U);
}

TEST_F(OpenApiTest, EveryRouteServedIsDocumentedAndEveryDocumentedOneIsServed) {
  std::set<Operation> served;
  for (const auto& r : api_->routes()) served.emplace(r.method, shape(r.pattern));
  ASSERT_GE(served.size(), 25U);

  std::set<Operation> documented;
  ASSERT_TRUE(doc_["paths"].IsMap());
  for (const auto& path : doc_["paths"]) {
    const std::string pattern = path.first.as<std::string>();
    for (const auto& member : path.second) {
      const std::string key = member.first.as<std::string>();
      if (key == "parameters" || key == "summary" || key == "description") continue;
      ASSERT_TRUE(std::find(kMethods.begin(), kMethods.end(), key) != kMethods.end())
          << pattern << ": '" << key << "' is not a method";
      const Operation op{upper(key), shape(pattern)};
      documented.insert(op);
    }
  }
  for (const Operation& op : served) {
    EXPECT_TRUE(documented.count(op))
        << op.first << " " << op.second << " is served but not in server/openapi.yaml";
  }
  for (const Operation& op : documented) {
    EXPECT_TRUE(served.count(op)) << op.first << " " << op.second
                                  << " is in server/openapi.yaml but not served";
  }
  EXPECT_TRUE(served.count({"GET", "/api/v1/events"}));
}

TEST_F(OpenApiTest, EveryOperationDeclaresItsCapturesAndAnswersSuccessAndAuth) {
  for (const auto& path : doc_["paths"]) {
    const std::string pattern = path.first.as<std::string>();
    for (const auto& member : path.second) {
      const std::string method = member.first.as<std::string>();
      if (std::find(kMethods.begin(), kMethods.end(), method) == kMethods.end()) continue;
      const YAML::Node op = member.second;
      const std::string where = upper(method) + " " + pattern;
      std::set<std::string> declared;
      for (const YAML::Node& list : {path.second["parameters"], op["parameters"]}) {
        if (!list) continue;
        for (const auto& p : list) {
          const YAML::Node param = parameter(p);
          ASSERT_TRUE(param) << where << ": a parameter's $ref does not resolve";
          if (param["in"].as<std::string>() == "path") {
            EXPECT_TRUE(param["required"] && param["required"].as<bool>()) << where;
            declared.insert(param["name"].as<std::string>());
          }
        }
      }
      for (const std::string& c : captures(pattern)) {
        EXPECT_TRUE(declared.count(c)) << where << ": {" << c << "} is not declared";
      }
      ASSERT_TRUE(op["responses"].IsMap()) << where;
      bool success = false;
      for (const auto& r : op["responses"]) success |= r.first.as<std::string>()[0] == '2';
      EXPECT_TRUE(success) << where << " answers no success";
      const bool open = op["security"] && op["security"].size() == 0;
      EXPECT_EQ(static_cast<bool>(op["responses"]["401"]), !open) << where;
      EXPECT_TRUE(op["operationId"]) << where;
    }
  }
}

TEST_F(OpenApiTest, EveryReferenceResolves) {
  std::size_t refs = 0;
  const std::function<void(const YAML::Node&, const std::string&)> walk =
      [&](const YAML::Node& node, const std::string& where) {
        if (node.IsMap()) {
          for (const auto& kv : node) {
            const std::string key = kv.first.as<std::string>();
            if (key == "$ref") {
              ++refs;
              const std::string ref = kv.second.as<std::string>();
              EXPECT_TRUE(resolve(ref)) << where << ": " << ref << " does not resolve";
            } else {
              walk(kv.second, where + "/" + key);
            }
          }
        } else if (node.IsSequence()) {
          for (std::size_t i = 0; i < node.size(); ++i) {
            walk(node[i], where + "[" + std::to_string(i) + "]");
          }
        }
      };
  walk(doc_, "");
  EXPECT_GT(refs, 100U);
}

}  // namespace
}  // namespace adit::server
