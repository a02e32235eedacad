#pragma once

// The HTML report of run folders (`ratvision report`, docs/report.md): one
// self-contained page with the comparison table of the bench and slam runs,
// and per folder its plots embedded as base64 PNGs (a tune folder: its
// sweep, ranking and tune.png). Reads the folders, never writes or prints.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ratvision::eval {

/// RFC 4648 base64 of `bytes`, with '=' padding and no line breaks.
std::string base64Encode(std::string_view bytes);

/// The PNG files of a run folder in the report's order, relative to it: the
/// top's, then each subfolder's (the run folders of results.json's "runs" in
/// their order, then any other subfolder by name). Within one folder the
/// known plots come first in a fixed order (pr.png, templates.png,
/// distance.png, map.png, posecells.png, tune.png), then any other PNG by
/// name. `run_folders` are the "folder" names of results.json's runs.
std::vector<std::filesystem::path> reportImages(const std::filesystem::path& folder,
                                                const std::vector<std::string>& run_folders);

/// The whole HTML page of `folders` (bench, slam and tune run folders, as
/// given). Throws an input error naming the folder when one is not a run
/// folder, was written by another command, or is unfinished (no complete
/// results.json; a tune folder without trials.jsonl or ranking.csv), and
/// naming the file of a plot that is not a PNG; the table's errors (eval::buildTable)
/// for runs that cannot share one table.
std::string buildReport(const std::vector<std::string>& folders);

}  // namespace ratvision::eval
