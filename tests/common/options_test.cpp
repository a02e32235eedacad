#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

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

TEST(Options, RangeIsInclusiveAtBothEnds) {
  EXPECT_NO_THROW(checkRange("w", "size", 1, 1, 10));
  EXPECT_NO_THROW(checkRange("w", "size", 10, 1, 10));
  EXPECT_THROW(checkRange("w", "size", 0, 1, 10), Error);
  EXPECT_THROW(checkRange("w", "size", 11, 1, 10), Error);
  EXPECT_NO_THROW(checkRange("w", "gain", 1.0, 0.0, 1.0));
  EXPECT_THROW(checkRange("w", "gain", std::nextafter(1.0, 2.0), 0.0, 1.0), Error);
  EXPECT_THROW(checkRange("w", "gain", std::nextafter(0.0, -1.0), 0.0, 1.0), Error);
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

struct Ints {
  int i = 0;
  unsigned u = 0;
  int64_t l = 0;
  uint64_t ul = 0;
  int16_t s = 0;
  uint8_t b = 0;
  double d = 0;
  template <class V>
  void visit(V& v) {
    v("i", i);
    v("u", u);
    v("l", l);
    v("ul", ul);
    v("s", s);
    v("b", b);
    v("d", d);
  }
  void check(const std::string& /*where*/) const {}
};

// Parsed from text, as a config file is: positive integers are uint64 there.
Ints ints(const std::string& text) { return optionsFromJson<Ints>(Json::parse(text), "ints.json"); }

std::string intsError(const std::string& text) {
  try {
    ints(text);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    return e.what();
  }
  return "";
}

TEST(Options, IntegersInTheRangeOfTheFieldType) {
  EXPECT_EQ(ints(R"({"i": 2147483647})").i, std::numeric_limits<int>::max());
  EXPECT_EQ(ints(R"({"i": -2147483648})").i, std::numeric_limits<int>::min());
  EXPECT_EQ(ints(R"({"u": 4294967295})").u, std::numeric_limits<unsigned>::max());
  EXPECT_EQ(ints(R"({"u": 0})").u, 0u);
  EXPECT_EQ(ints(R"({"l": 9223372036854775807})").l, std::numeric_limits<int64_t>::max());
  EXPECT_EQ(ints(R"({"l": -9223372036854775808})").l, std::numeric_limits<int64_t>::min());
  EXPECT_EQ(ints(R"({"ul": 18446744073709551615})").ul, std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(ints(R"({"s": -32768})").s, -32768);
  EXPECT_EQ(ints(R"({"b": 255})").b, 255);
  // Built in code, a positive value may be int64 rather than uint64.
  EXPECT_EQ(optionsFromJson<Ints>(Json{{"u", int64_t{4294967295}}}, "w").u, 4294967295u);
}

TEST(Options, IntegersOutsideTheFieldTypeNameKeyAndValue) {
  EXPECT_EQ(intsError(R"({"i": 2147483648})"),
            "ints.json: key 'i' = 2147483648 is outside its integer type [-2147483648, 2147483647]");
  EXPECT_NE(intsError(R"({"i": -2147483649})").find("'i' = -2147483649 is outside"), std::string::npos);
  EXPECT_NE(intsError(R"({"i": 4294967356})").find("'i' = 4294967356 is outside"), std::string::npos);
  EXPECT_NE(intsError(R"({"i": 18446744073709551615})").find("'i' = 18446744073709551615 is outside"),
            std::string::npos);
  EXPECT_EQ(intsError(R"({"u": -1})"), "ints.json: key 'u' = -1 is outside its integer type [0, 4294967295]");
  EXPECT_NE(intsError(R"({"u": 4294967296})").find("'u' = 4294967296 is outside"), std::string::npos);
  EXPECT_NE(intsError(R"({"l": 9223372036854775808})").find("'l' = 9223372036854775808"), std::string::npos);
  EXPECT_NE(intsError(R"({"ul": -1})").find("'ul' = -1 is outside its integer type [0, "), std::string::npos);
  EXPECT_NE(intsError(R"({"s": 32768})").find("'s' = 32768"), std::string::npos);
  EXPECT_NE(intsError(R"({"b": 256})").find("'b' = 256 is outside its integer type [0, 255]"), std::string::npos);
  EXPECT_NE(intsError(R"({"b": -1})").find("'b' = -1"), std::string::npos);
  // 2^64 does not fit uint64: the parser makes it a float, which is no integer.
  EXPECT_NE(intsError(R"({"ul": 18446744073709551616})").find("'ul' must be an integer"), std::string::npos);
  EXPECT_NE(intsError(R"({"i": 3.0})").find("'i' must be an integer, got 3.0"), std::string::npos);
}

TEST(Options, DoublesMustBeFinite) {
  EXPECT_DOUBLE_EQ(ints(R"({"d": 18446744073709551615})").d, 18446744073709551615.0);
  EXPECT_DOUBLE_EQ(ints(R"({"d": -1e308})").d, -1e308);
  for (double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::quiet_NaN()}) {
    try {
      optionsFromJson<Ints>(Json{{"d", bad}}, "w");
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("w: key 'd' must be a finite number"), std::string::npos) << e.what();
    }
  }
}

TEST(Options, EchoedValuesAndKeysAreAbbreviated) {
  const std::string huge(10000, 'x');
  const std::string type = configError(Json{{"size", huge}});
  EXPECT_NE(type.find("'size' must be an integer, got \"xxx"), std::string::npos) << type;
  EXPECT_NE(type.find("... (10002 bytes)"), std::string::npos) << type;
  EXPECT_LT(type.size(), 200u) << type;
  const std::string key = configError(Json{{huge, 1}});
  EXPECT_NE(key.find("unknown key 'xxx"), std::string::npos) << key;
  EXPECT_NE(key.find("valid keys: size, gain, flag, mode"), std::string::npos) << key;
  EXPECT_LT(key.size(), 200u) << key;
  EXPECT_LT(configError(Json::array({huge})).size(), 200u);
  // A key with a newline (an escaped "\n" in the file) leaves the message one line.
  EXPECT_EQ(configError(Json{{"a\nb", 1}}).find('\n'), std::string::npos);
  EXPECT_NE(configError(Json{{"a\nb", 1}}).find("unknown key 'a?b'"), std::string::npos);
}

TEST(Abbreviate, CutsLongValuesKeepingOneLineAndWholeCharacters) {
  EXPECT_EQ(abbreviate("short"), "short");
  EXPECT_EQ(abbreviate(std::string(80, 'a')), std::string(80, 'a'));
  EXPECT_EQ(abbreviate(std::string(81, 'a')), std::string(80, 'a') + "... (81 bytes)");
  EXPECT_EQ(abbreviate(std::string(10000, 'a')).size(), 80u + 17u);
  EXPECT_EQ(abbreviate("abcdef", 3), "abc... (6 bytes)");
  EXPECT_EQ(abbreviate("a\nb\tc\x7f" "d\r"), "a?b?c?d?");
  // U+00E9 is two bytes: cut before a character, never inside one.
  std::string e_acute;
  for (int i = 0; i < 50; ++i) e_acute += "\xc3\xa9";
  EXPECT_EQ(abbreviate(e_acute, 5), "\xc3\xa9\xc3\xa9... (100 bytes)");
  EXPECT_EQ(abbreviate(e_acute, 4), "\xc3\xa9\xc3\xa9... (100 bytes)");
}

}  // namespace
}  // namespace ratvision
