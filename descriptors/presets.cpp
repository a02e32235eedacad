#include "descriptors/presets.h"

#include <algorithm>

#include "common/error.h"
#include "common/file_io.h"

namespace ratvision::descriptors {

// Generated at build time from config/*.json (cmake/EmbedPresets.cmake).
extern const char* const kPresetNames[];
extern const char* const kPresetTexts[];
extern const size_t kNumPresets;

Preset parsePreset(const Json& json, const std::string& name, const std::string& where) {
  if (!json.is_object()) throwConfig(where + ": expected a JSON object");
  static const char* kKeys[] = {"descriptor", "options", "sequence", "source"};
  for (const auto& [key, unused] : json.items()) {
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throwConfig(where + ": unknown key '" + abbreviate(key) + "'; valid keys: descriptor, options, sequence, source");
    }
  }
  Preset p;
  p.name = name;
  p.where = where;
  auto d = json.find("descriptor");
  if (d == json.end() || !d->is_string()) throwConfig(where + ": key 'descriptor' must be a string");
  p.descriptor = d->get<std::string>();
  if (auto o = json.find("options"); o != json.end()) {
    if (!o->is_object()) throwConfig(where + ": key 'options' must be an object");
    p.options = *o;
  }
  if (auto s = json.find("sequence"); s != json.end()) {
    if (!s->is_object()) throwConfig(where + ": key 'sequence' must be an object");
    p.sequence = *s;
  }
  if (auto s = json.find("source"); s != json.end()) {
    if (!s->is_string()) throwConfig(where + ": key 'source' must be a string");
    p.source = s->get<std::string>();
  }
  return p;
}

const std::vector<Preset>& builtinPresets() {
  static const std::vector<Preset> presets = [] {
    std::vector<Preset> out;
    for (size_t i = 0; i < kNumPresets; ++i) {
      const std::string where = std::string("config/") + kPresetNames[i] + ".json";
      out.push_back(parsePreset(Json::parse(kPresetTexts[i]), kPresetNames[i], where));
    }
    std::sort(out.begin(), out.end(), [](const Preset& a, const Preset& b) { return a.name < b.name; });
    return out;
  }();
  return presets;
}

const Preset& findPreset(const std::string& name) {
  for (const auto& p : builtinPresets())
    if (p.name == name) return p;
  std::string list;
  for (const auto& p : builtinPresets()) list += (list.empty() ? "" : ", ") + p.name;
  throwConfig("unknown preset '" + abbreviate(name) + "'; valid presets: " + list);
}

Preset loadConfigFile(const std::filesystem::path& path) {
  return parsePreset(readJsonFile(path), path.stem().string(), path.string());
}

}  // namespace ratvision::descriptors
