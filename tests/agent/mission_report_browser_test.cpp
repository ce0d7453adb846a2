// The mission report in a real browser (issue 14): adit-server and a real adit-agent
// (simulated quadruped) as separate processes over Fast DDS on loopback run a short mission
// on the `receding` scenario (two tasks on its wall, one named with HTML in it), `adit report
// mission` writes the page, and headless chromium renders it: its DOM (--dump-dom) holds every
// task's row with the name as text, and its screenshot (PNG, decoded here with libpng) is
// drawn where the map and each chart are (positions from a copy of the page whose script
// writes them into the DOM). No network beyond loopback; every process stopped by its pid.

#include "adit/cli_client/run_cli.hpp"
#include "adit/sim/scenario.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <png.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using adit::test::slurp;
using adit::test::spawn;
using adit::test::stop_process;
using adit::test::wait_exit;
using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr const char* kOddName = "R1 again <b>bold</b> & 'co'";
constexpr int kWidth = 1280;

bool wait_until(const std::function<bool()>& done, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(200ms);
  }
  return done();
}

struct CliResult {
  int code{0};
  std::string out;
  std::string err;
};

// adit-server and one adit-agent on the `receding` scenario, in a temporary folder.
class RecedingSite {
 public:
  RecedingSite() {
    auto scenario = adit::sim::generate_scenario("receding", 1);
    adit::sim::write_scenario(scenario, dir_ / "receding");
    std::ofstream(dir_ / "site.toml")
        << "[database]\npath = \"site.db\"\n[dds]\ndomain = " << domain_.id()
        << "\n[fleet]\nlease_s = 3\n[api]\nport = 0\n";
  }
  ~RecedingSite() {
    if (server_ > 0) stop_process(server_);
    if (agent_ > 0) stop_process(agent_);
  }
  bool start_server() {
    server_ = spawn({ADIT_SERVER_EXE, "run", "--config", (dir_ / "site.toml").string(),
                     "--port-file", (dir_ / "port").string()},
                    dir_ / "server.log");
    if (!wait_until([&] { return fs::exists(dir_ / "port") && fs::file_size(dir_ / "port") > 0; },
                    120s)) {
      return false;
    }
    std::ifstream in(dir_ / "port");
    int port = 0;
    in >> port;
    url_ = "http://127.0.0.1:" + std::to_string(port);
    return port > 0;
  }
  void start_agent() {
    agent_ = spawn({ADIT_AGENT_EXE, "--scenario", (dir_ / "receding").string(), "--robot",
                    "quadruped-1", "--domain", std::to_string(domain_.id()), "--speed", "25"},
                   dir_ / "agent.log");
  }
  CliResult adit(std::vector<std::string> args) const {
    args.insert(args.begin(), {"--server", url_});
    std::ostringstream out;
    std::ostringstream err;
    const int code = adit::cli_client::run_cli(args, out, err);
    return {code, out.str(), err.str()};
  }
  json adit_json(std::vector<std::string> args) const {
    args.insert(args.begin(), "--json");
    const CliResult r = adit(args);
    EXPECT_EQ(r.code, 0) << r.err << r.out;
    return r.code == 0 ? json::parse(r.out) : json();
  }
  std::string logs() const {
    return "--- server.log\n" + slurp(dir_ / "server.log") + "--- agent.log\n" +
           slurp(dir_ / "agent.log");
  }
  fs::path dir() const { return dir_.path(); }

 private:
  adit::test::TempDir dir_;
  adit::test::DdsDomain domain_;
  pid_t server_{-1};
  pid_t agent_{-1};
  std::string url_;
};

// Runs headless chromium on `page` with `flags` (its own profile under `dir`, killed by its
// pid after 120 s); its output (stdout and stderr), or "" when it failed.
std::string chromium(const fs::path& dir, const fs::path& page, std::vector<std::string> flags) {
  std::vector<std::string> args{ADIT_CHROMIUM,
                                "--headless",
                                "--no-sandbox",
                                "--disable-gpu",
                                "--no-first-run",
                                "--disable-extensions",
                                "--hide-scrollbars",
                                "--force-device-scale-factor=1",
                                "--user-data-dir=" + (dir / "chromium-profile").string()};
  args.insert(args.end(), flags.begin(), flags.end());
  args.push_back("file://" + page.string());
  const fs::path log = dir / "chromium.log";
  const pid_t pid = spawn(args, log);
  if (pid <= 0) return "";
  int status = wait_exit(pid, 120s);
  if (status < 0) {
    stop_process(pid);
    ADD_FAILURE() << "chromium did not finish within 120 s: " << slurp(log);
    return "";
  }
  EXPECT_EQ(status, 0) << slurp(log);
  return slurp(log);
}

// The serialised DOM in chromium's output (its log lines around it dropped).
std::string dom_of(const std::string& output) {
  const auto from = output.find("<html");
  const auto to = output.rfind("</html>");
  if (from == std::string::npos || to == std::string::npos) return "";
  return output.substr(from, to + 7 - from);
}

struct Rect {
  int x{0}, y{0}, w{0}, h{0};
};

// The script of the probe copy: each [data-check] element's box on the page, CSS px.
constexpr const char* kProbe = R"(<script>
(function () {
  var out = [];
  document.querySelectorAll('[data-check]').forEach(function (e) {
    var r = e.getBoundingClientRect();
    out.push(e.getAttribute('data-check') + ' ' + Math.round(r.left + scrollX) + ' ' +
             Math.round(r.top + scrollY) + ' ' + Math.round(r.width) + ' ' + Math.round(r.height));
  });
  out.push('page 0 0 ' + document.documentElement.scrollWidth + ' ' +
           document.documentElement.scrollHeight);
  var p = document.createElement('pre');
  p.id = 'adit-layout';
  p.textContent = out.join('\n');
  document.body.appendChild(p);
})();
</script>)";

std::map<std::string, Rect> layout_of(const std::string& dom) {
  std::map<std::string, Rect> out;
  const auto from = dom.find("<pre id=\"adit-layout\">");
  if (from == std::string::npos) return out;
  const auto to = dom.find("</pre>", from);
  std::istringstream in(dom.substr(from + 22, to - from - 22));
  std::string name;
  Rect r;
  while (in >> name >> r.x >> r.y >> r.w >> r.h) out[name] = r;
  return out;
}

struct Image {
  int width{0}, height{0};
  std::vector<unsigned char> rgb;  // row-major, 3 bytes a pixel
};

Image read_png(const fs::path& file) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  Image out;
  if (png_image_begin_read_from_file(&png, file.c_str()) == 0) {
    ADD_FAILURE() << file << ": " << png.message;
    return out;
  }
  png.format = PNG_FORMAT_RGB;
  out.rgb.resize(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, out.rgb.data(), 0, nullptr) == 0) {
    ADD_FAILURE() << file << ": " << png.message;
    out.rgb.clear();
    return out;
  }
  out.width = static_cast<int>(png.width);
  out.height = static_cast<int>(png.height);
  return out;
}

struct Ink {
  int drawn{0};     // pixels not white
  int coloured{0};  // saturated pixels: data (paths, lines, bands, ROIs), not text or axes
};

Ink ink_in(const Image& img, const Rect& r) {
  Ink ink;
  for (int y = std::max(r.y, 0); y < std::min(r.y + r.h, img.height); ++y) {
    for (int x = std::max(r.x, 0); x < std::min(r.x + r.w, img.width); ++x) {
      const unsigned char* p = &img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)];
      const int hi = std::max({p[0], p[1], p[2]});
      const int lo = std::min({p[0], p[1], p[2]});
      ink.drawn += lo < 245 ? 1 : 0;
      ink.coloured += hi - lo > 80 ? 1 : 0;
    }
  }
  return ink;
}

std::string polygon_of(const json& roi) {
  std::string out;
  for (const json& p : roi) {
    if (!out.empty()) out += ";";
    out += std::to_string(p[0].get<double>()) + "," + std::to_string(p[1].get<double>()) + "," +
           std::to_string(p[2].get<double>());
  }
  return out;
}

TEST(MissionReportBrowser, ChromiumRendersTheReportOfARealMissionWithEveryTaskMapAndChart) {
  ASSERT_TRUE(fs::exists(ADIT_CHROMIUM))
      << ADIT_CHROMIUM << " is missing: install the Debian package chromium (deploy/bootstrap.sh)";
  RecedingSite site;
  ASSERT_TRUE(site.start_server()) << site.logs();
  const CliResult imported = site.adit({"site", "import", (site.dir() / "receding").string()});
  ASSERT_EQ(imported.code, 0) << imported.err << imported.out << site.logs();
  const json first = site.adit_json({"task", "show", "1"});
  ASSERT_TRUE(first.contains("roi")) << first.dump();
  const json added =
      site.adit_json({"task", "add", "--map", "receding", "--name", kOddName, "--polygon",
                      polygon_of(first["roi"]), "--platform", "ground"});
  ASSERT_TRUE(added.contains("id")) << added.dump();
  const std::int64_t second = added["id"].get<std::int64_t>();

  site.start_agent();
  ASSERT_TRUE(wait_until(
      [&] {
        return site.adit_json({"robot", "list"})["items"].size() == 1U;
      },
      120s))
      << site.logs();
  const json mission = site.adit_json({"mission", "start", "--map", "receding", "--name", "browser",
                                       "--tasks", "1," + std::to_string(second)});
  ASSERT_TRUE(mission.contains("id")) << mission.dump();
  const std::string id = std::to_string(mission["id"].get<std::int64_t>());
  ASSERT_TRUE(wait_until(
      [&] {
        return site.adit_json({"mission", "show", id})["status"] != "running";
      },
      300s))
      << site.logs();

  const fs::path out = site.dir() / "report";
  const CliResult written = site.adit({"report", "mission", id, "--out", out.string()});
  ASSERT_EQ(written.code, 0) << written.err;
  const fs::path page = out / ("mission-" + id + ".html");
  EXPECT_EQ(written.out, page.string() + "\n");
  const std::string html = slurp(page);
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.find("http:"), std::string::npos) << "no external URL";
  EXPECT_EQ(html.find("<script"), std::string::npos) << "no script";

  // The DOM chromium built: every task's row, the odd name as text, not as markup.
  const std::string dom = dom_of(chromium(site.dir(), page, {"--dump-dom"}));
  ASSERT_FALSE(dom.empty());
  for (const std::string& task : {std::string("1"), std::to_string(second)}) {
    EXPECT_NE(dom.find("<tr data-task=\"" + task + "\""), std::string::npos) << "task " << task;
  }
  EXPECT_NE(dom.find("R1 again &lt;b&gt;bold&lt;/b&gt; &amp; 'co'"), std::string::npos) << dom;
  EXPECT_EQ(dom.find("<b>bold</b>"), std::string::npos);

  // Where the map and the charts are, from the probe copy at the screenshot's width.
  std::string probe_html = html;
  probe_html.insert(probe_html.rfind("</body>"), kProbe);
  const fs::path probe = out / "probe.html";
  std::ofstream(probe) << probe_html;
  const auto layout = layout_of(dom_of(chromium(
      site.dir(), probe, {"--dump-dom", "--window-size=" + std::to_string(kWidth) + ",800"})));
  ASSERT_TRUE(layout.count("map")) << "no map in the layout";
  ASSERT_TRUE(layout.count("page"));
  std::vector<std::string> charts;
  for (const auto& [name, rect] : layout) {
    if (name.rfind("chart-", 0) == 0) charts.push_back(name);
  }
  EXPECT_GE(charts.size(), 8U) << "four charts of each run, of the two tasks at least";

  const int height = std::min(layout.at("page").h, 16000);
  const fs::path shot = site.dir() / "report.png";
  (void)chromium(site.dir(), page,
                 {"--screenshot=" + shot.string(),
                  "--window-size=" + std::to_string(kWidth) + "," + std::to_string(height)});
  const Image img = read_png(shot);
  ASSERT_EQ(img.width, kWidth);
  ASSERT_EQ(img.height, height);
  for (const auto& [name, rect] : layout) {
    if (name == "page") continue;
    ASSERT_LE(rect.y + rect.h, height) << name << " lies below the screenshot";
    ASSERT_GT(rect.w * rect.h, 1000) << name;
    const Ink ink = ink_in(img, rect);
    // Drawn: the map's floor plan covers much of its box; a chart has axes, text and data.
    EXPECT_GT(ink.drawn, rect.w * rect.h / (name == "map" ? 4 : 20)) << name;
    EXPECT_GT(ink.coloured, 60) << name << ": no data drawn (paths, ROIs, lines)";
  }
  // Blank elsewhere: the page background is white (the check above can fail).
  EXPECT_EQ(ink_in(img, Rect{kWidth - 20, 0, 20, 20}).drawn, 0);
}

}  // namespace
