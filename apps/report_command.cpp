#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/error.h"
#include "common/file_io.h"
#include "eval/report.h"

namespace ratvision::apps {
namespace fs = std::filesystem;

void addReportCommand(CLI::App& app, ReportArgs& a) {
  CLI::App* c = app.add_subcommand(
      "report", "One self-contained HTML page of run folders: their comparison table and plots (docs/report.md)");
  c->add_option("runs", a.folders, "Run folders of `ratvision bench`, `ratvision slam` or `ratvision tune`")
      ->required();
  c->add_option("--out", a.out, "The HTML file to write (atomically)")->required();
  c->add_flag("--force", a.force, "Replace an existing --out file");
  c->add_flag("--quiet", a.quiet, "No status output");
}

int runReport(const ReportArgs& a) {
  std::error_code ec;
  if (fs::is_directory(a.out, ec)) throwOutput(a.out + ": is a folder; --out names the report's file");
  if (fs::exists(a.out, ec) && !a.force) throwOutput(a.out + ": exists; --force replaces it");
  writeFileAtomic(a.out, eval::buildReport(a.folders));
  if (!a.quiet) std::fprintf(userErr(), "wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace ratvision::apps
