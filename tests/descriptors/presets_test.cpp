#include <gtest/gtest.h>

#include "common/error.h"
#include "descriptors/descriptor.h"
#include "descriptors/presets.h"

namespace ratvision::descriptors {
namespace {

TEST(Presets, EveryPresetCreatesItsDescriptor) {
  ASSERT_GE(builtinPresets().size(), 6u);
  for (const auto& p : builtinPresets()) {
    EXPECT_FALSE(p.source.empty()) << p.name;
    EXPECT_NO_THROW(Descriptor::create(p.descriptor, p.options)) << p.name;
  }
}

TEST(Presets, PublishedValues) {
  auto stlucia = Descriptor::create("intensity_profile", findPreset("openratslam_stlucia").options);
  EXPECT_DOUBLE_EQ(stlucia->matchThreshold(), 0.085);
  EXPECT_EQ(std::get<ShiftedSad>(stlucia->comparison()).shift, 5);
  EXPECT_EQ(stlucia->options()["image_crop_x_max"], 600);
  EXPECT_EQ(stlucia->options()["vt_normalisation"], 0.4);
  auto irat = Descriptor::create("intensity_profile", findPreset("openratslam_irat").options);
  EXPECT_EQ(irat->options()["template_y_size"], 20);
  EXPECT_EQ(std::get<ShiftedSad>(irat->comparison()).shift, 4);
  EXPECT_DOUBLE_EQ(irat->matchThreshold(), 0.03);
  auto nc = Descriptor::create("intensity_profile", findPreset("openratslam_newcollege").options);
  EXPECT_TRUE(std::get<ShiftedSad>(nc->comparison()).panoramic);
  EXPECT_EQ(nc->options()["vt_patch_normalisation"], 2);
  EXPECT_DOUBLE_EQ(nc->matchThreshold(), 0.054);
  EXPECT_DOUBLE_EQ(Descriptor::create("intensity_profile", findPreset("kyprou2009_indoor").options)->matchThreshold(), 0.06);
  EXPECT_DOUBLE_EQ(Descriptor::create("intensity_profile", findPreset("kyprou2009_outdoor").options)->matchThreshold(), 0.1);
  EXPECT_DOUBLE_EQ(Descriptor::create("intensity_profile", findPreset("kyprou2009_stlucia").options)->matchThreshold(), 0.09);
}

TEST(Presets, UnknownNameListsTheValidOnes) {
  try {
    findPreset("stlucia");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("valid presets: kyprou2009_indoor"), std::string::npos);
  }
}

TEST(Presets, ConfigFileErrorsNameTheFile) {
  EXPECT_THROW(parsePreset(Json{{"descriptor", "intensity_profile"}, {"extra", 1}}, "x", "x.json"), Error);
  EXPECT_THROW(parsePreset(Json{{"options", Json::object()}}, "x", "x.json"), Error);
  try {
    loadConfigFile("/nonexistent/cfg.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cfg.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace ratvision::descriptors
