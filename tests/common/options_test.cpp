#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/options.h"

namespace ratvision {
namespace {

struct Demo {
  int size = 3;
  double gain = 0.5;
  bool flag = false;
  std::string mode = "a";
  template <class V>
  void visit(V& v) {
    v("size", size, "cells");
    v("gain", gain, "ratio");
    v("flag", flag, "switch");
    v("mode", mode, "name");
  }
  void check(const std::string& where) const {
    checkRange(where, "size", size, 1, 10);
    checkRange(where, "gain", gain, 0.0, 1.0);
  }
};

std::string configError(const Json& j) {
  try {
    optionsFromJson<Demo>(j, "demo.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

TEST(Options, DefaultsFillAbsentKeys) {
  Demo d = optionsFromJson<Demo>(Json{{"size", 7}}, "demo");
  EXPECT_EQ(d.size, 7);
  EXPECT_DOUBLE_EQ(d.gain, 0.5);
  EXPECT_EQ(d.mode, "a");
}

TEST(Options, UnknownKeyListsTheValidOnes) {
  const std::string m = configError(Json{{"sise", 7}});
  EXPECT_NE(m.find("demo.json"), std::string::npos);
  EXPECT_NE(m.find("'sise'"), std::string::npos);
  EXPECT_NE(m.find("size, gain, flag, mode"), std::string::npos);
}

TEST(Options, WrongTypesAreRejected) {
  EXPECT_NE(configError(Json{{"size", "seven"}}).find("must be an integer"), std::string::npos);
  EXPECT_NE(configError(Json{{"size", 2.5}}).find("must be an integer"), std::string::npos);
  EXPECT_NE(configError(Json{{"flag", 1}}).find("true or false"), std::string::npos);
  EXPECT_NE(configError(Json{{"mode", 3}}).find("a string"), std::string::npos);
  EXPECT_NE(configError(Json::array()).find("JSON object"), std::string::npos);
}

TEST(Options, OutOfRangeNamesKeyAndRange) {
  const std::string m = configError(Json{{"size", -2}});
  EXPECT_NE(m.find("'size' = -2"), std::string::npos);
  EXPECT_NE(m.find("[1, 10]"), std::string::npos);
  EXPECT_THROW(checkRange("w", "gain", std::nan(""), 0.0, 1.0), Error);
}

TEST(Options, RoundTripsThroughJson) {
  Demo d;
  d.size = 9;
  d.mode = "b";
  Json j = optionsToJson(d);
  EXPECT_EQ(j.size(), 4u);
  Demo back = optionsFromJson<Demo>(j, "demo");
  EXPECT_EQ(back.size, 9);
  EXPECT_EQ(back.mode, "b");
}

}  // namespace
}  // namespace ratvision
