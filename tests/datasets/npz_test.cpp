// VPR_Tutorial's GT.npz and the .npy parser, on files the tests write.

#include <gtest/gtest.h>

#include <random>

#include "common/error.h"
#include "datasets/gt_formats.h"
#include "datasets/npy.h"
#include "tests/datasets/input_error.h"
#include "tests/support/gt_files.h"

namespace ratvision::datasets {
namespace {

using ratvision::testing::boolNpy;
using ratvision::testing::has;
using ratvision::testing::inputError;
using ratvision::testing::npyBytes;
using ratvision::testing::writeNpz;

// 3 references x 2 queries: cell [r][q].
const std::vector<std::vector<int>> kHard = {{1, 0}, {0, 0}, {0, 1}};
const std::vector<std::vector<int>> kSoft = {{1, 1}, {1, 0}, {0, 1}};

std::string dict(const std::string& descr, const std::string& shape, bool fortran = false) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
}

TEST(VprTutorialNpz, HardCellsAreHardPairsAndSoftOnlyCellsSoft) {
  auto p = writeNpz("npz/gt.npz", {{"GThard.npy", boolNpy(kHard)}, {"GTsoft.npy", boolNpy(kSoft)}});
  GroundTruth gt = loadVprTutorialNpz(p, 2, 3);
  EXPECT_EQ(gt.numQueries(), 2u);
  EXPECT_EQ(gt.numRefs(), 3u);
  EXPECT_EQ(gt.numPairs(), 4u);
  EXPECT_EQ(gt.numHardPairs(), 2u);
  EXPECT_TRUE(gt.isHard(0, 0));
  EXPECT_TRUE(gt.isHard(1, 2));
  EXPECT_TRUE(gt.isSoftOnly(1, 0));  // GTsoft[0][1]
  EXPECT_TRUE(gt.isSoftOnly(0, 1));  // GTsoft[1][0]
  EXPECT_FALSE(gt.contains(1, 1));
}

TEST(VprTutorialNpz, WithoutGTsoftEveryPairIsHard) {
  auto p = writeNpz("npz/hard_only.npz", {{"GThard.npy", boolNpy(kHard)}});
  GroundTruth gt = loadVprTutorialNpz(p, 2, 3);
  EXPECT_EQ(gt.numPairs(), 2u);
  EXPECT_FALSE(gt.hasSoftPairs());
}

TEST(VprTutorialNpz, FortranOrderVersion2AndDeflateReadTheSameMatrix) {
  auto c = writeNpz("npz/c.npz", {{"GThard.npy", boolNpy(kHard)}, {"GTsoft.npy", boolNpy(kSoft)}});
  auto f = writeNpz("npz/f.npz", {{"GThard.npy", boolNpy(kHard, true)}, {"GTsoft.npy", boolNpy(kSoft, true)}}, true);
  GroundTruth a = loadVprTutorialNpz(c, 2, 3), b = loadVprTutorialNpz(f, 2, 3);
  for (uint32_t q = 0; q < 2; ++q) {
    EXPECT_EQ(a.refsOf(q), b.refsOf(q));
    EXPECT_EQ(a.hardRefsOf(q), b.hardRefsOf(q));
  }
  // Fortran order really is column-major: the bytes 1,0,0,0,0,1 of (3, 2) are [0][0] and [2][1].
  const std::string v2 = npyBytes(dict("|b1", "(3, 2)", true), std::string("\1\0\0\0\0\1", 6), true);
  GroundTruth g = loadVprTutorialNpz(writeNpz("npz/v2.npz", {{"GThard.npy", v2}}), 2, 3);
  EXPECT_EQ(g.hardRefsOf(0), std::vector<uint32_t>{0});
  EXPECT_EQ(g.hardRefsOf(1), std::vector<uint32_t>{2});
}

TEST(VprTutorialNpz, IntegerDtypesOfZeroAndOneAreAccepted) {
  std::string u1("\1\0\0\0\0\1", 6), i8;
  for (char c : u1) i8 += std::string(1, c) + std::string(7, '\0');
  for (const auto& [descr, data] : {std::pair<std::string, std::string>{"|u1", u1}, {"<i8", i8}}) {
    auto p = writeNpz("npz/int.npz", {{"GThard.npy", npyBytes(dict(descr, "(3, 2)"), data)}});
    GroundTruth gt = loadVprTutorialNpz(p, 2, 3);
    EXPECT_EQ(gt.numHardPairs(), 2u) << descr;
    EXPECT_TRUE(gt.isHard(1, 2)) << descr;  // C order: byte 5 is [2][1]
    EXPECT_FALSE(gt.contains(1, 1)) << descr;
  }
  std::string two = u1;
  two[3] = 2;
  auto p = writeNpz("npz/two.npz", {{"GThard.npy", npyBytes(dict("|u1", "(3, 2)"), two)}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "two.npz: GThard.npy: cell [1][1] is 2; expected 0 or 1"));
}

TEST(VprTutorialNpz, AWrongDtypeNamesTheFileTheArrayAndTheDtype) {
  auto p = writeNpz("npz/f8.npz", {{"GThard.npy", npyBytes(dict("<f8", "(3, 2)"), std::string(48, '\0'))}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "f8.npz: GThard.npy: dtype (descr) '<f8' is not a boolean matrix"));
  p = writeNpz("npz/be.npz", {{"GThard.npy", npyBytes(dict(">i8", "(3, 2)"), std::string(48, '\0'))}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "be.npz: GThard.npy: dtype '>i8' is big-endian"));
}

TEST(VprTutorialNpz, AWrongShapeNamesTheArrayAndBothShapes) {
  // (queries, refs) instead of (refs, queries): the usual mistake.
  auto p = writeNpz("npz/shape.npz", {{"GThard.npy", boolNpy({{1, 0, 0}, {0, 0, 1}})}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }),
                  "shape.npz: GThard.npy: shape (2, 3) is not (references, queries) = (3, 2) of the folders"));
  p = writeNpz("npz/soft_shape.npz", {{"GThard.npy", boolNpy(kHard)}, {"GTsoft.npy", boolNpy({{1, 1}})}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "soft_shape.npz: GTsoft.npy: shape (1, 2) is not"));
  p = writeNpz("npz/3d.npz", {{"GThard.npy", npyBytes(dict("|b1", "(3, 2, 1)"), std::string(6, '\0'))}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "3d.npz: GThard.npy: 'shape' has 3 dimensions"));
  p = writeNpz("npz/short.npz", {{"GThard.npy", npyBytes(dict("|b1", "(3, 2)"), std::string(5, '\0'))}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "short.npz: GThard.npy: data is shorter than 'shape'"));
}

TEST(VprTutorialNpz, MissingGThardCorruptZipAndBadHeadersAreInputErrors) {
  auto p = writeNpz("npz/soft_only.npz", {{"GTsoft.npy", boolNpy(kSoft)}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "soft_only.npz: no GThard.npy"));
  p = ratvision::testing::writeFile("npz/junk.npz", "PK\3\4 this is not a zip archive at all");
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "junk.npz: cannot read the .npz (zip) file ("));
  const std::string good = ratvision::testing::slurp(writeNpz("npz/good.npz", {{"GThard.npy", boolNpy(kHard)}}));
  p = ratvision::testing::writeFile("npz/cut.npz", good.substr(0, good.size() - 30));
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "cut.npz: cannot read the .npz (zip) file"));
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(ratvision::testing::tmpRoot() / "npz/absent.npz", 2, 3); }),
                  "absent.npz: no such file"));
  p = writeNpz("npz/magic.npz", {{"GThard.npy", "NUMPY but not quite"}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "magic.npz: GThard.npy: not a .npy file"));
  p = writeNpz("npz/order.npz", {{"GThard.npy", npyBytes("{'descr': '|b1', 'fortran_order': maybe, 'shape': (3, 2)}", std::string(6, '\0'))}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "order.npz: GThard.npy: .npy header: 'fortran_order' must be True or False"));
  p = writeNpz("npz/noshape.npz", {{"GThard.npy", npyBytes("{'descr': '|b1', 'fortran_order': False}", std::string(6, '\0'))}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "noshape.npz: GThard.npy: .npy header: no 'shape'"));
  p = writeNpz("npz/empty.npz", {{"GThard.npy", boolNpy({{0, 0}, {0, 0}, {0, 0}})}});
  EXPECT_TRUE(has(inputError([&] { loadVprTutorialNpz(p, 2, 3); }), "empty.npz: GThard.npy has no true cell"));
}

TEST(NpyHeader, ReadsTheDictAsNumpyWritesIt) {
  const std::string b = npyBytes("{'descr': '<i8', 'fortran_order': True, 'shape': (7,), }", "");
  NpyHeader h = parseNpyHeader(b, "x.npy");
  EXPECT_EQ(h.descr, "<i8");
  EXPECT_TRUE(h.fortran_order);
  EXPECT_EQ(h.shape, std::vector<uint64_t>{7});
  EXPECT_EQ(h.data_offset % 64, 0u);
  EXPECT_EQ(parseNpyHeader(npyBytes("{\"shape\":(),\"descr\":\"|b1\",\"fortran_order\":False}", ""), "x").shape.size(), 0u);
  EXPECT_TRUE(has(inputError([&] { parseNpyHeader(npyBytes("{'descr': '|b1', 'fortran_order': False, 'shape': (2, 3), 'x': 1}", ""), "x.npy"); }),
                  "x.npy: .npy header: unknown key 'x'"));
  std::string v9 = npyBytes(dict("|b1", "(1, 1)"), "\1");
  v9[6] = 9;
  EXPECT_TRUE(has(inputError([&] { parseNpyHeader(v9, "x.npy"); }), "x.npy: .npy format version 9 is not 1, 2 or 3"));
}

TEST(VprTutorialNpz, MutatedFilesGiveOneLineInputErrorsOrGroundTruth) {
  const std::string good = ratvision::testing::slurp(
      writeNpz("npz/fuzz_src.npz", {{"GThard.npy", boolNpy(kHard)}, {"GTsoft.npy", boolNpy(kSoft)}}));
  std::mt19937 rng(19);
  for (int trial = 0; trial < 300; ++trial) {
    std::string s = good;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const size_t at = rng() % s.size();
      if (rng() % 4 == 0) s.resize(at);
      else s[at] = static_cast<char>(s[at] ^ (1 << (rng() % 8)));
      if (s.empty()) break;
    }
    auto p = ratvision::testing::writeFile("npz/fuzz.npz", s);
    try {
      loadVprTutorialNpz(p, 2, 3);
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
    }
  }
}

}  // namespace
}  // namespace ratvision::datasets
