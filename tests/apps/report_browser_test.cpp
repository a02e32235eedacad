// `ratvision report` in a real browser: headless Chromium loads the page of
// a small bench and slam run inside a checker page (an <iframe> and a script
// that writes what it finds into the DOM, which --dump-dom prints), so the
// report itself stays free of scripts. Checks the table and every image
// (decoded: naturalWidth > 0), no console message (a blocked fetch is one,
// by the page's Content-Security-Policy), and keeps a screenshot in the
// build tree: test-output/report_browser/ (docs/report.md). Skips without
// `chromium` on PATH, fails instead under CI.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/apps/cli_support.h"
#include "tests/support/shared_data.h"

namespace {
namespace fs = std::filesystem;
using namespace ratvision::testing;

constexpr int kSecondsPerBrowserRun = 120;  // a hung browser fails the test instead of hanging it

// Chromium's flags for one headless run with a fresh profile, as root too.
std::string chromium(const std::string& profile) {
  return "timeout " + std::to_string(kSecondsPerBrowserRun) +
         " chromium --headless --disable-gpu --no-sandbox --no-first-run --disable-extensions"
         " --disable-dev-shm-usage --allow-file-access-from-files --enable-logging=stderr --v=0 --user-data-dir=" +
         (tmpRoot() / profile).string();
}

// The console lines of a Chromium log ("...:CONSOLE:N] "message", source: ...").
std::vector<std::string> consoleLines(const std::string& log) {
  std::vector<std::string> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (line.find(":CONSOLE") != std::string::npos) out.push_back(line);
  return out;
}

// Loads the report in an iframe and lists, one line each: "tables N",
// "rows N" (of the first table), "scripts N", then "img ALT OK WIDTH" per image.
constexpr const char* kChecker = R"html(<!DOCTYPE html>
<html><head><meta charset="utf-8"><script>
function check(frame) {
  var out = [], d = frame.contentDocument;
  out.push('tables ' + d.querySelectorAll('table').length);
  var first = d.querySelector('table');
  out.push('rows ' + (first ? first.querySelectorAll('tbody tr').length : 0));
  out.push('scripts ' + d.querySelectorAll('script').length);
  d.querySelectorAll('img').forEach(function (img) {
    out.push('img ' + img.alt + ' ' + (img.complete && img.naturalWidth > 0) + ' ' + img.naturalWidth);
  });
  document.getElementById('result').textContent = out.join('\n') + '\nend';
}
</script></head><body>
<pre id="result">pending</pre>
<iframe src="REPORT" width="1280" height="2000" onload="check(this)"></iframe>
</body></html>
)html";

TEST(ReportBrowser, ChromiumShowsTheTableAndEveryImageWithoutAConsoleMessage) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0) {
    if (runningUnderCi()) GTEST_FAIL() << "CI is set but chromium is not on PATH (scripts/install-deps installs it)";
    GTEST_SKIP() << "chromium is not on PATH (scripts/install-deps installs it)";
  }
  const fs::path shots = fs::path(RATVISION_BINARY_DIR) / "test-output" / "report_browser";
  fs::remove_all(shots);
  fs::create_directories(shots);
  const fs::path bench = smallRun("bench"), slam = smallRun("slam");
  const fs::path report = shots / "report.html";
  const Result r = run("report --quiet --out " + report.string() + " " + bench.string() + " " + slam.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::set<std::string> pngs;  // every PNG of both folders
  for (const fs::path& folder : {bench, slam})
    for (const auto& e : fs::recursive_directory_iterator(folder))
      if (e.path().extension() == ".png") pngs.insert(fs::relative(e.path(), folder).string());

  std::string checker = kChecker;
  checker.replace(checker.find("REPORT"), 6, "file://" + fs::absolute(report).string());
  const fs::path page = writeFile("checker.html", checker);
  const fs::path dom = tmpRoot() / "dom.html", log = tmpRoot() / "chromium.log";
  const std::string dump = chromium("profile-dom") + " --virtual-time-budget=20000 --dump-dom file://" +
                           page.string() + " >" + dom.string() + " 2>" + log.string();
  ASSERT_EQ(std::system(dump.c_str()), 0) << slurp(log);
  const std::string text = slurp(dom);
  const size_t begin = text.find("<pre id=\"result\">"), end = text.find("</pre>");
  ASSERT_NE(begin, std::string::npos) << text;
  const std::string result = text.substr(begin + 17, end - begin - 17);
  ASSERT_TRUE(has(result, "\nend")) << "the checker did not finish: " << result;
  EXPECT_TRUE(has(result, "tables 1\n")) << result;
  EXPECT_TRUE(has(result, "rows 2\n")) << result;  // the bench run and the slam run
  EXPECT_TRUE(has(result, "scripts 0\n")) << result;
  std::set<std::string> shown;
  std::istringstream lines_in(result);
  for (std::string line; std::getline(lines_in, line);) {
    if (line.rfind("img ", 0) != 0) continue;
    std::istringstream l(line.substr(4));
    std::string alt, ok;
    l >> alt >> ok;
    EXPECT_EQ(ok, "true") << "broken image: " << line;
    EXPECT_TRUE(shown.insert(alt).second) << "twice: " << alt;
  }
  EXPECT_EQ(shown, pngs);
  EXPECT_EQ(consoleLines(slurp(log)), std::vector<std::string>{});

  // The screenshot, kept; not blank: the page has text, tables and plots.
  const fs::path shot = shots / "screenshot.png";
  const std::string take = chromium("profile-shot") + " --window-size=1280,2000 --screenshot=" + shot.string() +
                           " file://" + fs::absolute(report).string() + " >/dev/null 2>" + log.string();
  ASSERT_EQ(std::system(take.c_str()), 0) << slurp(log);
  EXPECT_EQ(consoleLines(slurp(log)), std::vector<std::string>{});
  const cv::Mat image = cv::imread(shot.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty()) << shot;
  EXPECT_EQ(image.cols, 1280);
  EXPECT_EQ(image.rows, 2000);
  cv::Mat dark;
  cv::compare(image, 200, dark, cv::CMP_LT);
  EXPECT_GT(cv::countNonZero(dark), image.total() / 50) << "the screenshot is nearly blank: " << shot;
}

}  // namespace
