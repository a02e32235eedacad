// The `ratvision` command line: parses arguments and calls the modules.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/allocator.h"
#include "common/error.h"

namespace {

// Messages are cut here; abbreviate() also shows a library's newlines as '?'.
constexpr size_t kMaxMessage = 400;
constexpr const char* kCommands[] = {"bench", "slam", "tune", "table", "report", "synth", "describe", "presets"};

// The first argument that is not an option names the command; CLI11 would
// answer a misspelt one with "A subcommand is required".
std::string unknownCommand(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.empty() || arg[0] == '-') continue;
    for (const char* c : kCommands)
      if (arg == c) return "";
    return arg;
  }
  return "";
}

// An empty value (`--out ""`, `--frames ""`) is never a name or a range:
// a usage error naming the option, for every option of every command.
void refuseEmptyValues(const CLI::App& command) {
  for (const CLI::Option* opt : command.get_options()) {
    if (opt->get_expected_min() == 0) continue;  // a flag
    for (const std::string& v : opt->results())
      if (v.empty()) throw CLI::ValidationError(opt->get_name() + ": the value is empty");
  }
  for (const CLI::App* sub : command.get_subcommands()) refuseEmptyValues(*sub);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ratvision;
  apps::silenceLibraryOutput();
  std::FILE* err = apps::userErr();
  // Frames are processed one after another and images are small: OpenCV's
  // thread pool only adds synchronisation (it made the FT profile 9x
  // slower), and single-core timings are what docs/performance.md reports.
  cv::setNumThreads(1);
  keepLargeBuffersInHeap();
  CLI::App app{"RatVision: loop-closure benchmarks for RatSLAM-style visual front ends"};
  app.require_subcommand(1);
  apps::BenchArgs bench;
  apps::addBenchCommand(app, bench);
  apps::SlamArgs slam;
  apps::addSlamCommand(app, slam);
  apps::TuneArgs tune;
  apps::addTuneCommand(app, tune);
  apps::TableArgs table;
  apps::addTableCommand(app, table);
  apps::ReportArgs report;
  apps::addReportCommand(app, report);
  apps::SynthArgs synth;
  apps::addSynthCommand(app, synth);
  apps::DescribeArgs describe;
  apps::addDescribeCommand(app, describe);
  bool presets_quiet = false;  // accepted as by every command; the listing is the output
  apps::addPresetsCommand(app, presets_quiet);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  try {
    if (const std::string bad = unknownCommand(argc, argv); !bad.empty()) {
      std::fprintf(err, "ratvision: usage error: unknown command '%s'; commands: bench, slam, tune, table, report, synth, describe, presets\n",
                   abbreviate(bad).c_str());
      return 2;
    }
    if (argc == 1) {
      std::fprintf(err, "ratvision: usage error: a command is required: bench, slam, tune, table, report, synth, describe or presets (see --help)\n");
      return 2;
    }
    app.parse(argc, argv);
    refuseEmptyValues(app);
    if (app.got_subcommand("bench")) return apps::runBench(bench, command_line);
    if (app.got_subcommand("slam")) return apps::runSlam(slam, command_line);
    if (app.got_subcommand("tune")) return apps::runTune(tune, command_line);
    if (app.got_subcommand("table")) return apps::runTable(table);
    if (app.got_subcommand("report")) return apps::runReport(report);
    if (app.got_subcommand("synth")) return apps::runSynth(synth);
    if (app.got_subcommand("describe")) return apps::runDescribe(describe);
    if (app.got_subcommand("presets")) return apps::runPresets();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Every usage error is one line (CLI11 itself adds "Run with --help").
    std::fprintf(err, "ratvision: usage error: %s (see --help)\n", abbreviate(e.what(), kMaxMessage).c_str());
    return 2;
  } catch (const Error& e) {
    std::fprintf(err, "ratvision: error: %s\n", abbreviate(e.what(), kMaxMessage).c_str());
    return static_cast<int>(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(err, "ratvision: internal error: %s\n", abbreviate(e.what(), kMaxMessage).c_str());
    return 1;
  }
  return 0;
}
