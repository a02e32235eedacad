#pragma once

// Comparison tables from run folders (`ratvision table`, docs/tables.md):
// read the runs of bench and slam folders and the trials of tune folders,
// choose rows, a pivot column and
// metrics by name, mark the best value of each metric column, and format the
// table as Markdown, CSV, LaTeX (booktabs), JSON or HTML. Pure functions but the
// reader.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/options.h"

namespace ratvision::eval {

/// One run (one entry of results.json's "runs", or one finished trial of a
/// tune folder) of a run folder.
struct TableRun {
  std::string folder;   // the run folder as given
  std::string command;  // "bench", "slam" or "tune": what wrote the folder
  std::string dataset;  // short name: "synthetic 320x240", "nordland-64x32 summer/winter", ...
  Json dataset_json;    // the folder's dataset description without "odometry": equal means the same data
  Json run;             // the runs[] entry; a trial's as a bench run's (docs/tables.md, "Tune folders")
  Json context;         // results.json without "runs" (dataset, config, software, ...); a tune
                        // folder's {"dataset", "config": {min_gap, store}, "sweep"}
};

/// The runs of one run folder: a bench or slam folder's runs, a tune
/// folder's finished trials. Throws an input error naming the folder when
/// it is missing, is not a RatVision run folder, was written by another
/// command, has no complete results.json, or (tune) has no readable
/// trials.jsonl with its sweep and a finished trial.
std::vector<TableRun> readRunFolder(const std::filesystem::path& folder);

/// Which way a metric is better; kNone is never marked.
enum class Better { kHigher, kLower, kNone };

/// What to tabulate; empty fields take the defaults of docs/tables.md.
struct TableSpec {
  std::vector<std::string> rows;     // row keys (descriptor, dataset, options.NAME, ...)
  std::string columns;               // pivot key: one column per metric and value; "" = none
  std::vector<std::string> metrics;  // paths in a run entry: retrieval.auc, learning.tp, map.ate_rmse_m, ...
  bool paper = false;                // the FT-RatSLAM paper's Table 1 (fixes rows and metrics)
  bool chance = false;               // each metric with a chance value followed by it (a random ranking's)
  std::optional<int> digits;         // decimals of non-integer metrics; default 3, the paper style 1
};

struct TableColumn {
  std::string header;
  bool metric = false;   // a metric (a number) or a key (text)
  bool integer = false;  // every value is an integer: shown without decimals
  bool percent = false;  // in percent: '%' after the value in Markdown and LaTeX
  Better better = Better::kNone;
};

struct TableCell {
  bool present = false;  // false: missing ("–", empty in CSV, null in JSON), never 0
  std::string text;      // a key's value, or the metric rounded to the table's digits
  double number = 0.0;   // a metric: the rounded value (what the text says)
  bool best = false;     // the best value of its metric column (within its dataset)
};

struct Table {
  std::vector<TableColumn> columns;
  std::vector<std::vector<TableCell>> rows;
  size_t key_columns = 0;  // the leading key columns
};

/// The table of `runs`. Runs of one dataset scored with different min
/// gaps count as different datasets, "NAME (gap N)". Throws a config error naming the key or metric that
/// no run has, a metric that is not a number, two runs that fall into one
/// cell (naming both folders), or options that contradict the style; an
/// input error naming the folder for mixed datasets where the table claims
/// one (dataset neither a row nor the column key), for one dataset name that
/// stands for different data, and for a slam folder in the paper style.
Table buildTable(const std::vector<TableRun>& runs, const TableSpec& spec);

/// GitHub Markdown; best values in bold; a key that repeats the row above in
/// the first of several key columns is left blank (grouping).
std::string formatMarkdown(const Table& table);
/// RFC 4180: a field with a comma, quote or line break is quoted; every key
/// repeated; missing cells empty; no marking.
std::string formatCsv(const Table& table);
/// A booktabs tabular; best values in \textbf; special characters escaped;
/// grouping as in Markdown, with a \midrule between groups.
std::string formatLatex(const Table& table);
/// {"columns": [...], "rows": [[...]], "best": [[...]]}: metrics as rounded
/// numbers, missing cells null.
std::string formatJson(const Table& table);

/// An HTML <table>: a <thead> of headers and a <tbody>; best values in
/// <strong>, missing cells "–", metric cells of class "num"; grouping as in
/// Markdown; text escaped.
std::string formatHtml(const Table& table);

/// `text` with LaTeX's special characters escaped.
std::string latexEscape(const std::string& text);
/// `text` with HTML's & < > " as character references (for text and
/// double-quoted attributes).
std::string htmlEscape(const std::string& text);

}  // namespace ratvision::eval
