// The mission report in a real browser (issue 14): adit-server and a real adit-agent
// (simulated quadruped) as separate processes over Fast DDS on loopback run a short mission
// on the `receding` scenario (two tasks on its wall, one named with HTML in it), `adit report
// mission` writes the page, and headless chromium renders it: its DOM (--dump-dom) holds every
// task's row with the name as text, and its screenshot (PNG, decoded here with libpng) is
// drawn where the map and each chart are (positions from a copy of the page whose script
// writes them into the DOM). No network beyond loopback; every process stopped by its pid.

#include "operator_site.hpp"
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

using adit::test::CliResult;
using adit::test::OperatorSite;
using adit::test::polygon_of;
using adit::test::slurp;
using adit::test::spawn;
using adit::test::stop_process;
using adit::test::wait_exit;
using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr const char* kOddName = "R1 again <b>bold</b> & 'co'";
constexpr int kWidth = 1280;

const auto wait_until = OperatorSite::wait_until;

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

TEST(MissionReportBrowser, ChromiumRendersTheReportOfARealMissionWithEveryTaskMapAndChart) {
  ASSERT_TRUE(fs::exists(ADIT_CHROMIUM))
      << ADIT_CHROMIUM << " is missing: install the Debian package chromium (deploy/bootstrap.sh)";
  OperatorSite site("receding");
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

  site.start_agent("quadruped-1");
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
