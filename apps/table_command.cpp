#include <cstdio>
#include <filesystem>
#include <optional>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/error.h"
#include "common/output_folder.h"
#include "eval/table.h"

namespace ratvision::apps {
namespace fs = std::filesystem;

void addTableCommand(CLI::App& app, TableArgs& a) {
  CLI::App* c = app.add_subcommand(
      "table", "Comparison table of bench, slam and tune run folders: Markdown, CSV, LaTeX or JSON (docs/tables.md)");
  c->add_option("runs", a.folders, "Run folders of `ratvision bench`, `ratvision slam` or `ratvision tune`")->required();
  c->add_option("--rows", a.rows,
                "Row keys, comma-separated: folder, command, dataset, descriptor, preset, backend, mode, trial, or "
                "a path such as options.NAME (default: descriptor; dataset first when there are several; backend "
                "for slam; trial and the searched options for tune)")
      ->delimiter(',')
      ->allow_extra_args(false);
  c->add_option("--columns", a.columns, "Pivot key: one column per metric and value of this key");
  c->add_option("--metrics", a.metrics,
                "Metrics, comma-separated paths in a run, e.g. retrieval.auc,learning.tp,map.ate_rmse_m")
      ->delimiter(',')
      ->allow_extra_args(false);
  c->add_option("--style", a.style, "plain, or paper: the FT-RatSLAM paper's Table 1 from bench learning mode")
      ->capture_default_str()
      ->check(CLI::IsMember({"plain", "paper"}));
  c->add_flag("--chance", a.chance,
              "Follow each metric that has one by its chance value (a random ranking on the same queries)");
  c->add_option("--format", a.format, "Output format")
      ->capture_default_str()
      ->check(CLI::IsMember({"markdown", "csv", "latex", "json"}));
  c->add_option("--digits", a.digits, "Decimals of non-integer metrics (default 3; 1 in the paper style)")
      ->check(integerIn(0, 12));
  c->add_option("--out", a.out, "Write the table to this file (atomically) instead of stdout");
  c->add_flag("--force", a.force, "Replace an existing --out file");
  c->add_flag("--quiet", a.quiet, "No status output");
}

int runTable(const TableArgs& a) {
  eval::TableSpec spec;
  spec.rows = a.rows;
  spec.columns = a.columns;
  spec.metrics = a.metrics;
  spec.paper = a.style == "paper";
  spec.chance = a.chance;
  if (a.digits >= 0) spec.digits = a.digits;
  std::optional<OutputFile> out;
  if (!a.out.empty()) out.emplace(a.out, a.force, "table", std::vector<fs::path>(a.folders.begin(), a.folders.end()));
  std::vector<eval::TableRun> runs;
  for (const auto& folder : a.folders) {
    std::vector<eval::TableRun> r = eval::readRunFolder(folder);
    runs.insert(runs.end(), r.begin(), r.end());
  }
  const eval::Table table = eval::buildTable(runs, spec);
  const std::string text = a.format == "csv"     ? eval::formatCsv(table)
                           : a.format == "latex" ? eval::formatLatex(table)
                           : a.format == "json"  ? eval::formatJson(table)
                                                 : eval::formatMarkdown(table);
  if (!out) {
    // fwrite, not fputs: a NUL byte in a label must not end the table.
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
      throwOutput("standard output: write failed");
    return 0;
  }
  out->commit(text);
  if (!a.quiet) std::fprintf(userErr(), "wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace ratvision::apps
