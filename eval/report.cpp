#include "eval/report.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "eval/table.h"
#include "eval/tune.h"

namespace ratvision::eval {
namespace fs = std::filesystem;
namespace {

// The plots RatVision writes, in the report's order, and what each shows.
struct KnownPlot {
  const char* file;     // the file name
  const char* caption;  // what it shows
};
constexpr KnownPlot kKnownPlots[] = {
    {"pr.png", "precision-recall curves of the runs"},
    {"recall_at_n.png", "recall@N of the runs, N = 1..25, and a random ranking's"},
    {"templates.png", "view-cell activity: template id against frame"},
    {"distance.png", "distance matrix: queries (rows) against references (columns)"},
    {"map.png", "experience map over the ground truth aligned to it"},
    {"posecells.png", "pose-cell activity"},
    {"tune.png", "the metric against the searched options"},
};
constexpr size_t kMaxRankingRows = 50;  // trials of a tune ranking shown; the rest is in ranking.csv
constexpr std::string_view kPngSignature = "\x89PNG\r\n\x1a\n";

// Page style: system fonts only, nothing fetched.
constexpr const char* kStyle = R"(body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1400px; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; border-bottom: 1px solid #ccc; margin-top: 2em; } h3 { font-size: 1.1em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f0f0f0; } .num { text-align: right; font-variant-numeric: tabular-nums; }
figure { display: inline-block; margin: 0.5em 1em 1em 0; vertical-align: top; max-width: 600px; }
img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; } code { font-size: 0.95em; }
)";

// Known plots by their place in kKnownPlots, then any other name by name.
bool plotOrder(const fs::path& a, const fs::path& b) {
  const auto rank = [](const fs::path& p) {
    for (size_t i = 0; i < std::size(kKnownPlots); ++i)
      if (p.filename() == kKnownPlots[i].file) return i;
    return std::size(kKnownPlots);
  };
  const size_t ra = rank(a), rb = rank(b);
  return ra != rb ? ra < rb : a.filename() < b.filename();
}

// The PNG files directly in `dir`, relative to `base`, in plot order.
std::vector<fs::path> pngsIn(const fs::path& base, const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(base / dir, ec))
    if (e.path().extension() == ".png" && e.is_regular_file(ec)) out.push_back(dir / e.path().filename());
  std::sort(out.begin(), out.end(), plotOrder);
  return out;
}

std::string captionOf(const fs::path& image) {
  for (const KnownPlot& k : kKnownPlots)
    if (image.filename() == k.file) return k.caption;
  return "";
}

// One <figure>: the PNG inline, its caption naming the file.
std::string figure(const fs::path& folder, const fs::path& image) {
  const fs::path file = folder / image;
  const std::string bytes = readTextFile(file);
  if (bytes.compare(0, kPngSignature.size(), kPngSignature) != 0) throwInput(file.string() + ": not a PNG file");
  const std::string caption = captionOf(image);
  return "<figure><img src=\"data:image/png;base64," + base64Encode(bytes) + "\" alt=\"" +
         htmlEscape(image.string()) + "\"><figcaption><code>" + htmlEscape(image.string()) + "</code>" +
         (caption.empty() ? "" : ": " + caption) + "</figcaption></figure>\n";
}

// The figures of a folder's images, under one <h3> per subfolder.
std::string figures(const fs::path& folder, const std::vector<fs::path>& images) {
  std::string out;
  fs::path current;
  for (const fs::path& image : images) {
    if (image.parent_path() != current) {
      current = image.parent_path();
      out += "<h3><code>" + htmlEscape(current.string()) + "/</code></h3>\n";
    }
    out += figure(folder, image);
  }
  return out;
}

// A small HTML table of text rows, the first row the header.
std::string textTable(const std::vector<std::vector<std::string>>& rows) {
  std::string out = "<table>\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    const char* cell = r == 0 ? "th" : "td";
    out += "<tr>";
    for (const auto& s : rows[r]) out += std::string("<") + cell + ">" + htmlEscape(s) + "</" + cell + ">";
    out += "</tr>\n";
  }
  return out + "</table>\n";
}

// A JSON value as text: a string as it is, anything else as JSON.
std::string text(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string section(size_t index, const std::string& folder, const std::string& summary, const std::string& body) {
  return "<section id=\"folder-" + std::to_string(index) + "\">\n<h2><code>" + htmlEscape(folder) +
         "</code></h2>\n<p>" + summary + "</p>\n" + body + "</section>\n";
}

// A bench or slam folder: what ran, the skipped runs, every plot.
std::string runSection(size_t index, const std::string& folder, const std::vector<TableRun>& runs) {
  std::vector<std::string> run_folders;
  std::string skipped;
  for (const TableRun& r : runs) {
    const Json& f = r.run.value("folder", Json());
    if (f.is_string()) run_folders.push_back(f.get<std::string>());
    if (r.run.contains("skipped"))
      skipped += "<li>" + htmlEscape(text(r.run.value("label", Json("")))) + ": " +
                 htmlEscape(text(r.run["skipped"])) + "</li>\n";
  }
  const std::string summary = "<code>ratvision " + htmlEscape(runs[0].command) + "</code>, dataset " +
                              htmlEscape(runs[0].dataset) + ", " + std::to_string(runs.size()) +
                              (runs.size() == 1 ? " run" : " runs");
  std::string body;
  if (!skipped.empty()) body += "<p>Skipped:</p>\n<ul>\n" + skipped + "</ul>\n";
  return section(index, folder, summary, body + figures(folder, reportImages(folder, run_folders)));
}

// A tune folder: the sweep (the first line of trials.jsonl), the ranking
// (ranking.csv, its first rows) and its plots (tune.png when there).
std::string tuneSection(size_t index, const std::string& folder) {
  const fs::path log_path = fs::path(folder) / "trials.jsonl";
  const fs::path ranking_path = fs::path(folder) / "ranking.csv";
  std::error_code ec;
  if (!fs::exists(log_path, ec))
    throwInput(folder + ": a tune folder without trials.jsonl (the sweep did not start)");
  const TrialLog log = readTrialLog(log_path);
  if (!log.sweep.is_object()) throwInput(log_path.string() + ": no sweep on its first line");
  if (!fs::exists(ranking_path, ec)) throwInput(folder + ": no ranking.csv (the sweep did not finish)");
  const Json& s = log.sweep;
  const auto field = [&](const char* k) { return s.contains(k) ? text(s[k]) : "–"; };
  std::vector<std::vector<std::string>> sweep = {{"key", "value"},
                                                 {"descriptor", field("descriptor")},
                                                 {"metric", field("metric")},
                                                 {"mode", field("mode")},
                                                 {"strategy", field("strategy")},
                                                 {"trials finished", std::to_string(log.trials.size())},
                                                 {"dataset", field("dataset")}};
  if (s.contains("space") && s["space"].is_object())
    for (const auto& [k, v] : s["space"].items()) sweep.push_back({"space: " + k, v.dump()});
  std::string body = "<h3>Sweep</h3>\n" + textTable(sweep);

  std::vector<std::vector<std::string>> ranking;
  std::istringstream in(readTextFile(ranking_path));
  size_t trials = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    if (!ranking.empty()) ++trials;
    if (ranking.size() <= kMaxRankingRows) ranking.push_back(splitCsvLine(line));
  }
  body += "<h3>Ranking</h3>\n";
  if (ranking.empty()) throwInput(ranking_path.string() + ": empty (no header)");
  body += textTable(ranking);
  if (trials > kMaxRankingRows)
    body += "<p>The first " + std::to_string(kMaxRankingRows) + " of " + std::to_string(trials) +
            " trials; all of them are in <code>ranking.csv</code>.</p>\n";
  const std::string summary = "<code>ratvision tune</code>, " + std::to_string(log.trials.size()) + " trials";
  return section(index, folder, summary, body + figures(folder, reportImages(folder, {})));
}

}  // namespace

std::string base64Encode(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
                       static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int shift = 18; shift >= 0; shift -= 6) out += kAlphabet[(v >> shift) & 63];
  }
  const size_t rest = bytes.size() - i;  // 0, 1 or 2 bytes: 2 or 3 characters and '=' padding to 4
  if (rest > 0) {
    uint32_t v = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) v |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::vector<fs::path> reportImages(const fs::path& folder, const std::vector<std::string>& run_folders) {
  std::vector<fs::path> out = pngsIn(folder, "");
  std::set<std::string> subs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_directory(ec)) subs.insert(e.path().filename().string());
  // The runs' folders first, in the order of results.json; any other after them by name.
  std::vector<std::string> order;
  const auto listed = [&](const std::string& s) { return std::find(order.begin(), order.end(), s) != order.end(); };
  for (const auto& r : run_folders)
    if (subs.count(r) && !listed(r)) order.push_back(r);
  for (const auto& s : subs)
    if (!listed(s)) order.push_back(s);
  for (const auto& s : order) {
    const std::vector<fs::path> in = pngsIn(folder, s);
    out.insert(out.end(), in.begin(), in.end());
  }
  return out;
}

std::string buildReport(const std::vector<std::string>& folders) {
  std::vector<TableRun> all;
  std::string sections, contents;
  for (size_t i = 0; i < folders.size(); ++i) {
    const std::string& folder = folders[i];
    std::error_code ec;
    // A tune folder has its own section and no row in the table.
    if (fs::is_directory(folder, ec) && runFolderCommand(folder) == "tune") {
      sections += tuneSection(i + 1, folder);
    } else {
      const std::vector<TableRun> runs = readRunFolder(folder);
      all.insert(all.end(), runs.begin(), runs.end());
      sections += runSection(i + 1, folder, runs);
    }
    contents += "<li><a href=\"#folder-" + std::to_string(i + 1) + "\"><code>" + htmlEscape(folder) +
                "</code></a></li>\n";
  }
  std::string table = "<h2>Comparison</h2>\n";
  table += all.empty() ? "<p>No bench or slam runs, so no comparison table.</p>\n" : formatHtml(buildTable(all, {}));
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; style-src "
         "'unsafe-inline'\">\n<title>RatVision report</title>\n<style>\n" +
         std::string(kStyle) + "</style>\n</head>\n<body>\n<h1>RatVision report</h1>\n<ul>\n" + contents + "</ul>\n" +
         table + sections + "</body>\n</html>\n";
}

}  // namespace ratvision::eval
