#include "descriptors/presets.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "descriptors/descriptor.h"

namespace ratvision::descriptors {
namespace {

// The presets as their sources give them, written out by hand from
// config/*.json (which cites the paper, dataset config or docs page).
const Json& expectedPresets() {
  static const Json kExpected = Json::parse(R"({
    "kyprou2009_indoor": {"descriptor": "intensity_profile", "source": "Kyprou 2009", "threshold": 0.06,
      "options": {"template_x_size": 60, "template_y_size": 1, "vt_normalisation": 0,
                  "profile_sum_normalisation": false, "vt_shift_match": 5, "vt_step_match": 1,
                  "vt_match_threshold": 0.06}},
    "kyprou2009_outdoor": {"descriptor": "intensity_profile", "source": "Kyprou 2009", "threshold": 0.1,
      "options": {"template_x_size": 60, "template_y_size": 1, "vt_normalisation": 0,
                  "profile_sum_normalisation": false, "vt_shift_match": 5, "vt_step_match": 1,
                  "vt_match_threshold": 0.1}},
    "kyprou2009_stlucia": {"descriptor": "intensity_profile", "source": "Kyprou 2009", "threshold": 0.09,
      "options": {"template_x_size": 60, "template_y_size": 1, "vt_normalisation": 0,
                  "profile_sum_normalisation": false, "vt_shift_match": 5, "vt_step_match": 1,
                  "vt_match_threshold": 0.09}},
    "milford2012_seqslam": {"descriptor": "intensity_profile", "source": "Milford and Wyeth 2012 (SeqSLAM", "threshold": 0.1,
      "options": {"template_x_size": 64, "template_y_size": 32, "vt_normalisation": 0, "vt_patch_normalisation": 4,
                  "vt_min_patch_normalisation_std": 1e-6, "vt_shift_match": 0, "vt_match_threshold": 0.1}},
    "openseqslam": {"descriptor": "intensity_profile", "source": "Suenderhauf 2013 (OpenSeqSLAM", "threshold": 0.1,
      "options": {"template_x_size": 64, "template_y_size": 32, "vt_normalisation": 0, "vt_patch_normalisation": 4,
                  "vt_min_patch_normalisation_std": 1e-6, "vt_shift_match": 0, "vt_match_threshold": 0.1},
      "sequence": {"method": "openseqslam", "ds": 10, "vmin": 0.8, "vmax": 1.2, "contrast_window": 10,
                   "uniqueness_window": 10, "threshold": 0.9}},
    "openseqslam2": {"descriptor": "intensity_profile", "source": "Talbot et al. 2018 (OpenSeqSLAM2.0", "threshold": 0.1,
      "options": {"template_x_size": 64, "template_y_size": 32, "vt_normalisation": 0, "vt_patch_normalisation": 4,
                  "vt_min_patch_normalisation_std": 1e-6, "vt_shift_match": 0, "vt_match_threshold": 0.1},
      "sequence": {"method": "traj", "ds": 15, "vmin": 0.8, "vmax": 1.2, "v_step": 0.1, "contrast_window": 10,
                   "uniqueness_window": 10, "threshold": 0.9}},
    "openratslam_irat": {"descriptor": "intensity_profile", "source": "config_irataus", "threshold": 0.03,
      "options": {"image_crop_y_max": 150, "template_x_size": 60, "template_y_size": 20, "vt_shift_match": 4,
                  "vt_step_match": 1, "vt_normalisation": 0, "vt_match_threshold": 0.03}},
    "openratslam_newcollege": {"descriptor": "intensity_profile", "source": "config_oxford_newcollege",
      "threshold": 0.054,
      "options": {"template_x_size": 60, "template_y_size": 10, "vt_panoramic": true, "vt_shift_match": 25,
                  "vt_step_match": 5, "vt_normalisation": 0, "vt_patch_normalisation": 2,
                  "vt_match_threshold": 0.054}},
    "openratslam_stlucia": {"descriptor": "intensity_profile", "source": "config_stlucia", "threshold": 0.085,
      "options": {"image_crop_x_min": 40, "image_crop_x_max": 600, "image_crop_y_min": 150,
                  "image_crop_y_max": 300, "template_x_size": 60, "template_y_size": 10, "vt_shift_match": 5,
                  "vt_step_match": 1, "vt_normalisation": 0.4, "vt_match_threshold": 0.085}},
    "orb_murartal": {"descriptor": "orb", "source": "Mur-Artal", "threshold": 0.92,
      "options": {"nfeatures": 1000, "scale_factor": 1.2, "nlevels": 8, "fast_threshold": 20,
                  "edge_threshold": 19, "patch_size": 31}},
    "prasser2004_gabor": {"descriptor": "gabor_grid", "source": "Prasser, Wyeth and Milford 2004", "threshold": 20.0,
      "options": {"image_width": 64, "image_height": 48, "filter_size": 11, "sigma": 2.0,
                  "frequency": 0.7853981633974483, "orientations": 2, "scales": 1, "gamma": 0.3, "delta": 0.7,
                  "receptive_field": 3.0, "spacing": 6, "d_max": 20.0, "expectation_window": 4}},
    "yu2020_ft_profile": {"descriptor": "ft_profile", "source": "Yu, Wu, Xu, Sun and Shi 2020", "threshold": 0.05,
      "options": {"template_x_size": 60, "template_y_size": 1, "vt_normalisation": 0,
                  "profile_sum_normalisation": false, "vt_shift_match": 5, "vt_step_match": 1,
                  "vt_match_threshold": 0.05, "vt_overlap": "full", "saliency_band": "mean", "smooth_space": "lab",
                  "saliency_scale": 1.0, "saliency_normalisation": "lab", "saliency_lab_scale": 100.0}}
  })");
  return kExpected;
}

TEST(Presets, EveryPresetResolvesToTheValuesOfItsSource) {
  std::vector<std::string> names;
  for (const auto& p : builtinPresets()) names.push_back(p.name);
  std::vector<std::string> want;
  for (const auto& [name, unused] : expectedPresets().items())
    want.push_back(name);  // sorted by nlohmann
  EXPECT_EQ(names, want);
  for (const auto& p : builtinPresets()) {
    SCOPED_TRACE(p.name);
    if (!expectedPresets().contains(p.name)) continue;
    const Json& e = expectedPresets()[p.name];
    EXPECT_EQ(p.descriptor, e["descriptor"].get<std::string>());
    EXPECT_NE(p.source.find(e["source"].get<std::string>()), std::string::npos) << p.source;
    EXPECT_EQ(p.options, e["options"]);  // the file holds exactly these keys and values
    EXPECT_EQ(p.sequence, e.value("sequence", Json(nullptr)));  // a sequence stage only where the source has one
    const auto d = Descriptor::create(p.descriptor, p.options, p.where);
    EXPECT_EQ(d->name(), p.descriptor);
    EXPECT_DOUBLE_EQ(d->matchThreshold(), e["threshold"].get<double>());
    // Every key the preset sets resolves to its value; every other key keeps
    // the descriptor's default.
    const Json resolved = d->options();
    const Json defaults = Descriptor::create(p.descriptor, Json::object())->options();
    for (const auto& [key, value] : resolved.items()) {
      if (e["options"].contains(key)) {
        EXPECT_EQ(value, e["options"][key]) << key;
      } else {
        EXPECT_EQ(value, defaults[key]) << key;
      }
    }
    for (const auto& [key, unused] : e["options"].items())
      EXPECT_TRUE(resolved.contains(key)) << key;
  }
}

TEST(Presets, ProfilePresetsCompareAsTheirSourcesSay) {
  // The comparison each profile preset hands the matcher: grid, shift, step, panoramic.
  struct Want {
    const char* name;
    int rows, cols, shift, step;
    bool panoramic;
  };
  // New College sets neither shift nor step, so OpenRatSLAM's defaults apply:
  // step 5 (its panoramic offsets 0, 5, ..., 55) and shift 25 (unused there).
  const Want wants[] = {{"kyprou2009_indoor", 1, 60, 5, 1, false},
                        {"milford2012_seqslam", 32, 64, 0, 1, false},
                        {"openratslam_irat", 20, 60, 4, 1, false},
                        {"openratslam_newcollege", 10, 60, 25, 5, true},
                        {"openratslam_stlucia", 10, 60, 5, 1, false},
                        {"yu2020_ft_profile", 1, 60, 5, 1, false}};
  for (const Want& w : wants) {
    const Preset& p = findPreset(w.name);
    const ShiftedSad c =
        std::get<ShiftedSad>(Descriptor::create(p.descriptor, p.options)->comparison());
    EXPECT_EQ(c.rows, w.rows) << w.name;
    EXPECT_EQ(c.cols, w.cols) << w.name;
    EXPECT_EQ(c.shift, w.shift) << w.name;
    EXPECT_EQ(c.step, w.step) << w.name;
    EXPECT_EQ(c.panoramic, w.panoramic) << w.name;
    EXPECT_FALSE(c.total) << w.name;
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
  EXPECT_EQ(std::get<ShiftedSad>(nc->comparison()).step, 5);  // OpenRatSLAM's default: the file sets none
  auto seq = Descriptor::create("intensity_profile", findPreset("milford2012_seqslam").options);
  EXPECT_EQ(seq->options()["vt_patch_normalisation"], 4);  // a 9x9 window for SeqSLAM's 8x8 patch
  EXPECT_EQ(std::get<ShiftedSad>(seq->comparison()).shift, 0);
  EXPECT_DOUBLE_EQ(Descriptor::create("intensity_profile", findPreset("kyprou2009_indoor").options)->matchThreshold(), 0.06);
  EXPECT_DOUBLE_EQ(Descriptor::create("intensity_profile", findPreset("kyprou2009_outdoor").options)->matchThreshold(), 0.1);
  EXPECT_DOUBLE_EQ(Descriptor::create("intensity_profile", findPreset("kyprou2009_stlucia").options)->matchThreshold(), 0.09);
}

TEST(Presets, UnknownNameListsTheValidOnes) {
  try {
    findPreset("stlucia");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("valid presets: kyprou2009_indoor, kyprou2009_outdoor, kyprou2009_stlucia, milford2012_seqslam, openratslam_irat"), std::string::npos);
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
