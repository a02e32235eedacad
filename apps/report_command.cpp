#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/error.h"
#include "common/output_folder.h"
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
  OutputFile out(a.out, a.force, "report", std::vector<fs::path>(a.folders.begin(), a.folders.end()));
  out.commit(eval::buildReport(a.folders));
  if (!a.quiet) std::fprintf(userErr(), "wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace ratvision::apps
