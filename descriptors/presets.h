#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/options.h"

namespace ratvision::descriptors {

/// A named descriptor configuration with the source of its values. Preset
/// files live in config/ and are compiled into the binary.
struct Preset {
  std::string name;
  std::string source;
  std::string descriptor;
  Json options = Json::object();
  Json sequence = nullptr;  // the sequence stage's options ({...}), null: single images (matching/sequence.h)
  /// Where the options come from, for errors (Descriptor::create's `where`):
  /// "config/<name>.json" for a built-in preset, the file's path for a config file.
  std::string where;
};

/// The presets of config/*.json, sorted by name.
const std::vector<Preset>& builtinPresets();

/// The built-in preset of that name; throws a config error listing the
/// valid names otherwise.
const Preset& findPreset(const std::string& name);

/// Reads a config file of the preset form {"descriptor": ..., "options":
/// {...}, "sequence": {...}, "source": ...} ("sequence" optional); throws a config error naming the file and key.
Preset loadConfigFile(const std::filesystem::path& path);

/// Parses the preset form from JSON; `where` names it in errors and is kept
/// as Preset::where.
Preset parsePreset(const Json& json, const std::string& name, const std::string& where);

}  // namespace ratvision::descriptors
