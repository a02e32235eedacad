#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "apps/console.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/output_folder.h"
#include "datasets/image_file.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"
#include "eval/plots.h"

namespace ratvision::apps {
namespace fs = std::filesystem;

void addDescribeCommand(CLI::App& app, DescribeArgs& a) {
  CLI::App* c = app.add_subcommand(
      "describe", "Describe one image: descriptor.json and a picture of the intermediate stages");
  c->add_option("image", a.image, "Image file")->required();
  c->add_option("--descriptor", a.descriptor, "Descriptor name (default options unless --config/--preset)");
  c->add_option("--preset", a.preset, "Built-in preset");
  c->add_option("--config", a.config, "Descriptor config JSON file {descriptor, options, source}");
  c->add_option("--out", a.out, "Output folder")->required();
  c->add_option("--max-pixels", a.max_pixels, "Largest image accepted, pixels (width x height)")
      ->capture_default_str()
      ->check(integerIn(1, kMaxPixelsLimit));
  c->add_flag("--force", a.force, "Replace an earlier RatVision output folder");
  c->add_flag("--quiet", a.quiet, "No status output");
}

int runDescribe(const DescribeArgs& a) {
  if (!a.preset.empty() && !a.config.empty()) throwConfig("give --preset or --config, not both");
  descriptors::Preset spec;
  if (!a.preset.empty()) {
    spec = descriptors::findPreset(a.preset);
  } else if (!a.config.empty()) {
    spec = descriptors::loadConfigFile(a.config);
  } else if (!a.descriptor.empty()) {
    spec.descriptor = a.descriptor;
  } else {
    throwConfig("name a descriptor: --descriptor NAME, --preset NAME or --config FILE");
  }
  if (!a.descriptor.empty() && a.descriptor != spec.descriptor) {
    throwConfig("--descriptor " + a.descriptor + " disagrees with the preset's or config's descriptor '" +
                spec.descriptor + "'");
  }
  std::vector<std::filesystem::path> inputs = {a.image};
  if (!a.config.empty()) inputs.emplace_back(a.config);
  OutputFolder out(a.out, a.force, "describe", inputs);
  const cv::Mat image = datasets::readImage(a.image, a.max_pixels);
  const auto descriptor = descriptors::Descriptor::create(spec.descriptor, spec.options, spec.where);
  descriptor->checkImageSize(image.size());
  const descriptors::DescriptorValue value = descriptor->compute(image);
  const std::vector<descriptors::Stage> stages = descriptor->stages(image);

  Json j = {{"descriptor", descriptor->name()},
            {"preset", spec.name.empty() ? Json(nullptr) : Json(spec.name)},
            {"image", a.image},
            {"image_size", {image.cols, image.rows}},
            {"options", descriptor->options()},
            {"blank", descriptor->isBlank(value)},
            {"value", descriptors::valueToJson(value)}};
  Json stage_names = Json::array();
  for (const auto& s : stages) stage_names.push_back(s.name);
  j["stages"] = stage_names;
  eval::writePng(eval::renderStages(stages), out.path() / "stages.png");
  writeFileAtomic(out.path() / "descriptor.json", j.dump(2) + "\n");
  out.commit();
  if (!a.quiet) std::printf("wrote %s/descriptor.json and stages.png\n", out.target().c_str());
  return 0;
}

}  // namespace ratvision::apps
