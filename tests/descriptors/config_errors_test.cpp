#include <gtest/gtest.h>

#include <string>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "descriptors/intensity_profile.h"
#include "descriptors/presets.h"
#include "tests/support/temp_dir.h"

namespace ratvision::descriptors {
namespace {

using ratvision::testing::freshDir;
using ratvision::testing::writeFile;

// The config error of loading `text` as the config file `folder`/my.json
// and creating its descriptor, or "" when both succeed.
std::string configFileError(const std::string& folder, const std::string& text) {
  try {
    const Preset p = loadConfigFile(writeFile(folder + "/my.json", text));
    Descriptor::create(p.descriptor, p.options, p.where);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

std::string createError(const std::string& name, const Json& options, const std::string& where = "") {
  try {
    Descriptor::create(name, options, where);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

TEST(ConfigErrors, OptionErrorsNameTheConfigFile) {
  const std::string dir = "config_errors_file";
  const std::string path = (freshDir(dir) / "my.json").string();
  EXPECT_EQ(configFileError(dir, R"({"descriptor": "intensity_profile", "options": {"vt_shift_match": -1}})"),
            path + ": intensity_profile: key 'vt_shift_match' = -1 is out of range [0, 29]");
  EXPECT_EQ(configFileError(dir, R"({"descriptor": "orb", "options": {"nfeatures": "many"}})"),
            path + ": orb: key 'nfeatures' must be an integer, got \"many\"");
  EXPECT_EQ(configFileError(dir, R"({"descriptor": "sift"})").rfind(path + ": unknown descriptor 'sift'; valid", 0), 0u);
  const auto ok = writeFile(dir + "/ok.json", R"({"descriptor": "orb"})");
  EXPECT_EQ(loadConfigFile(ok).where, ok.string());
  // Without a `where`, as before: the descriptor alone.
  EXPECT_EQ(createError("intensity_profile", {{"vt_shift_match", -1}}),
            "intensity_profile: key 'vt_shift_match' = -1 is out of range [0, 29]");
  EXPECT_EQ(createError("gabor_grid", {{"scales", 0}}, "preset x"),
            "preset x: gabor_grid: key 'scales' = 0 is out of range [1, 8]");
}

TEST(ConfigErrors, BuiltinPresetsNameTheirFile) {
  for (const auto& p : builtinPresets()) EXPECT_EQ(p.where, "config/" + p.name + ".json");
  Json options = findPreset("openratslam_stlucia").options;
  options["template_x_size"] = 0;
  EXPECT_EQ(createError("intensity_profile", options, findPreset("openratslam_stlucia").where),
            "config/openratslam_stlucia.json: intensity_profile: key 'template_x_size' = 0 is out of range [1, 4096]");
}

TEST(ConfigErrors, ConfigFileValuesThatDoNotFit) {
  const std::string dir = "config_errors_values";
  const std::string path = (freshDir(dir) / "my.json").string();
  const std::string wrapped =
      configFileError(dir, R"({"descriptor": "intensity_profile", "options": {"template_x_size": 4294967356}})");
  EXPECT_EQ(wrapped.rfind(path + ": intensity_profile: key 'template_x_size' = 4294967356 is outside", 0), 0u)
      << wrapped;
  const std::string overflow =
      configFileError(dir, R"({"descriptor": "intensity_profile", "options": {"vt_match_threshold": 1e999}})");
  EXPECT_EQ(overflow.rfind(path + ": invalid JSON: ", 0), 0u) << overflow;
  const std::string deep = configFileError(
      dir, R"({"descriptor": "orb", "options": {"nfeatures": )" + std::string(100000, '[') + "}}");
  EXPECT_EQ(deep, path + ": JSON nested deeper than 64 levels");
}

TEST(ConfigErrors, EchoedNamesAndValuesAreAbbreviated) {
  const std::string huge(10000, 'q');
  auto short_and_cut = [&](const std::string& m, size_t limit) {
    EXPECT_NE(m.find("qqq... (1000"), std::string::npos) << m;
    EXPECT_LT(m.size(), limit) << m;
  };
  short_and_cut(createError(huge, Json::object(), "my.json"), 200);
  short_and_cut(createError("ft_profile", {{"saliency_band", huge}}), 200);
  short_and_cut(createError("orb", {{"index", huge}}), 200);
  short_and_cut(createError("orb", {{"nfeatures", huge}}), 200);
  try {
    parsePreset(Json{{huge, 1}}, "x", "x.json");
    FAIL();
  } catch (const Error& e) {
    short_and_cut(e.what(), 200);
  }
  try {
    findPreset(huge);
    FAIL();
  } catch (const Error& e) {
    short_and_cut(e.what(), 500);  // with the list of the presets
  }
}

TEST(ConfigErrors, PatchNormalisationWindowAtMostTheLargerTemplateSide) {
  // 60 x 10: window 2p+1 <= 60, so p <= 29.
  const Json wide = {{"template_x_size", 60}, {"template_y_size", 10}};
  Json o = wide;
  o["vt_patch_normalisation"] = 29;
  auto d = Descriptor::create("intensity_profile", o);
  cv::Mat image(10, 60, CV_8UC1);
  cv::randu(image, 0, 256);
  const auto values = std::get<DenseDescriptor>(d->compute(image)).values;
  ASSERT_EQ(values.size(), 600u);
  for (double v : values) ASSERT_TRUE(v >= 0.0 && v <= 1.0) << v;
  o["vt_patch_normalisation"] = 30;
  EXPECT_EQ(createError("intensity_profile", o),
            "intensity_profile: key 'vt_patch_normalisation' = 30 is out of range [0, 29]: the window 2p+1 "
            "must not exceed the 60x10 template's larger side");
  o["vt_patch_normalisation"] = -1;
  EXPECT_NE(createError("intensity_profile", o).find("'vt_patch_normalisation' = -1"), std::string::npos);
  // 5 x 21 (the larger side vertical): p <= 10; the FT profile checks the same grid.
  Json tall = {{"template_x_size", 5}, {"template_y_size", 21}, {"vt_shift_match", 1}, {"vt_patch_normalisation", 10}};
  EXPECT_NO_THROW(Descriptor::create("intensity_profile", tall));
  EXPECT_NO_THROW(Descriptor::create("ft_profile", tall));
  tall["vt_patch_normalisation"] = 11;
  EXPECT_NE(createError("intensity_profile", tall).find("= 11 is out of range [0, 10]"), std::string::npos);
  EXPECT_NE(createError("ft_profile", tall).find("ft_profile: key 'vt_patch_normalisation' = 11"), std::string::npos);
}

}  // namespace
}  // namespace ratvision::descriptors
