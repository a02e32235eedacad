// The `ratvision` command line: parses arguments and calls the modules.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>

#include "apps/commands.h"
#include "common/allocator.h"
#include "common/error.h"

int main(int argc, char** argv) {
  using namespace ratvision;
  // Frames are processed one after another and images are small: OpenCV's
  // thread pool only adds synchronisation (it made the FT profile 9x
  // slower), and single-core timings are what docs/performance.md reports.
  cv::setNumThreads(1);
  keepLargeBuffersInHeap();
  CLI::App app{"RatVision: loop-closure benchmarks for RatSLAM-style visual front ends"};
  app.require_subcommand(1);
  apps::BenchArgs bench;
  apps::addBenchCommand(app, bench);
  apps::SynthArgs synth;
  apps::addSynthCommand(app, synth);
  apps::DescribeArgs describe;
  apps::addDescribeCommand(app, describe);
  apps::addPresetsCommand(app);
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  try {
    app.parse(argc, argv);
    if (app.got_subcommand("bench")) return apps::runBench(bench, command_line);
    if (app.got_subcommand("synth")) return apps::runSynth(synth);
    if (app.got_subcommand("describe")) return apps::runDescribe(describe);
    if (app.got_subcommand("presets")) return apps::runPresets();
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every usage error exits with 2.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "ratvision: error: %s\n", e.what());
    return static_cast<int>(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ratvision: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
