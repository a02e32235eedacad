#include "eval/result_files.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/error.h"
#include "common/file_io.h"

namespace ratvision::eval {
namespace {

namespace fs = std::filesystem;
using matching::LearningEvent;
using matching::Match;
using matching::QueryMatches;

fs::path outDir() {
  const fs::path dir = fs::path(RATVISION_BINARY_DIR) / "test_out" / "eval_result_files";
  fs::create_directories(dir);
  return dir;
}

const double kAwkward[] = {0.1, 1.0 / 3.0, 1e-300, 123456789.123456789, 2.5, 0.0, 7e22};

TEST(FormatNumber, RoundTripsAndStaysShort) {
  for (double v : kAwkward) EXPECT_EQ(std::stod(formatNumber(v)), v) << formatNumber(v);
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(2.0), "2");
  EXPECT_EQ(formatNumber(INFINITY), "inf");
  EXPECT_EQ(formatNumber(-INFINITY), "-inf");
}

TEST(ResultFiles, MatchesRoundTrip) {
  std::vector<QueryMatches> matches = {
      {0, 5, {Match{3, kAwkward[0], 1}, Match{1, kAwkward[1], -2}}},
      {1, 0, {}},
      {4, 9, {Match{8, kAwkward[2], 0}, Match{2, kAwkward[3], 0}, Match{0, kAwkward[6], 0}}}};
  const fs::path path = outDir() / "matches.csv";
  writeMatchesCsv(matches, path);
  EXPECT_EQ(readTextFile(path).substr(0, 24), "query,rank,ref,distance\n");
  const std::vector<MatchRow> rows = readMatchesCsv(path);
  ASSERT_EQ(rows.size(), 5u);
  size_t i = 0;
  for (const auto& qm : matches) {
    for (size_t r = 0; r < qm.best.size(); ++r, ++i) {
      EXPECT_EQ(rows[i].query, qm.query);
      EXPECT_EQ(rows[i].rank, r + 1);
      EXPECT_EQ(rows[i].ref, qm.best[r].id);
      EXPECT_EQ(rows[i].distance, qm.best[r].error);  // exact
    }
  }
}

TEST(ResultFiles, PrRoundTrip) {
  const std::vector<PrPoint> curve = {{kAwkward[0], 1.0, 0.2}, {kAwkward[1], 2.0 / 3.0, 0.4},
                                      {kAwkward[3], 0.5, 1.0 / 7.0}};
  const fs::path path = outDir() / "pr.csv";
  writePrCsv(curve, path);
  const auto back = readPrCsv(path);
  ASSERT_EQ(back.size(), curve.size());
  for (size_t i = 0; i < curve.size(); ++i) {
    EXPECT_EQ(back[i].threshold, curve[i].threshold);
    EXPECT_EQ(back[i].precision, curve[i].precision);
    EXPECT_EQ(back[i].recall, curve[i].recall);
  }
}

TEST(ResultFiles, TemplatesRoundTripWithInfinity) {
  const std::vector<LearningEvent> events = {
      {0, 0, true, INFINITY}, {1, 0, false, kAwkward[1]}, {2, 1, true, kAwkward[3]},
      {3, matching::kBlankTemplate, false, INFINITY}};
  const fs::path path = outDir() / "templates.csv";
  writeTemplatesCsv(events, path);
  EXPECT_EQ(readTextFile(path),
            "frame,template,status,error\n0,0,new,inf\n1,0,matched," + formatNumber(kAwkward[1]) +
                "\n2,1,new," + formatNumber(kAwkward[3]) + "\n3,blank,blank,inf\n");
  const auto back = readTemplatesCsv(path);
  ASSERT_EQ(back.size(), events.size());
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(back[i].frame, events[i].frame);
    EXPECT_EQ(back[i].template_id, events[i].template_id);
    EXPECT_EQ(back[i].is_new, events[i].is_new);
    EXPECT_EQ(back[i].error, events[i].error);
  }
}

TEST(ResultFiles, WriteFailureNamesTheFile) {
  const fs::path path = outDir() / "no_such_folder" / "pr.csv";
  try {
    writePrCsv({}, path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(ResultFiles, ReadErrorsNameFileAndLine) {
  const fs::path path = outDir() / "bad.csv";
  auto expectInput = [&](const std::string& content, const std::string& where) {
    writeFileAtomic(path, content);
    try {
      readTemplatesCsv(path);
      FAIL() << "no error for " << content;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find(path.string() + ":" + where), std::string::npos)
          << e.what();
    }
  };
  expectInput("frame,template,error\n", "1:");
  expectInput("frame,template,status,error\n0,0,new,inf\n1,x,matched,1\n", "3:");
  expectInput("frame,template,status,error\n0,0,old,inf\n", "2:");
  expectInput("frame,template,status,error\n0,0,new\n", "2:");
  expectInput("frame,template,status,error\n0,-1,new,1\n", "2:");
}

TEST(ResultFiles, ReadersAcceptCrlfLineEndsAndBlankLines) {
  const fs::path path = outDir() / "crlf.csv";
  writeFileAtomic(path, "query,rank,ref,distance\r\n0,1,3,0.5\r\n\r\n2,1,1,inf\r\n\n");
  const std::vector<MatchRow> rows = readMatchesCsv(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].query, 0u);
  EXPECT_EQ(rows[0].rank, 1u);
  EXPECT_EQ(rows[0].ref, 3u);
  EXPECT_EQ(rows[0].distance, 0.5);
  EXPECT_EQ(rows[1].query, 2u);
  EXPECT_EQ(rows[1].ref, 1u);
  EXPECT_EQ(rows[1].distance, INFINITY);
}

TEST(ResultFiles, MatchesReaderRejectsRankZeroAndTrailingCharacters) {
  const fs::path path = outDir() / "bad_matches.csv";
  auto lineOfError = [&](const std::string& content) -> std::string {
    writeFileAtomic(path, "query,rank,ref,distance\n" + content);
    try {
      readMatchesCsv(path);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      const std::string what = e.what();
      const std::string prefix = path.string() + ":";
      if (what.rfind(prefix, 0) != 0) return "no file in: " + what;
      return what.substr(prefix.size(), what.find(':', prefix.size()) - prefix.size());
    }
    return "no error";
  };
  EXPECT_EQ(lineOfError("0,1,1,0.5\n"), "no error");
  EXPECT_EQ(lineOfError("0,0,1,0.5\n"), "2");              // ranks are 1-based
  EXPECT_EQ(lineOfError("0,1,1,0.5\n1,1,2x,0.5\n"), "3");  // an index with trailing characters
  EXPECT_EQ(lineOfError("0,1,1,0.5x\n"), "2");             // a number with trailing characters
  EXPECT_EQ(lineOfError(",1,1,0.5\n"), "2");               // an empty index
  EXPECT_EQ(lineOfError("0,1,1,\n"), "2");                 // an empty number
}

}  // namespace
}  // namespace ratvision::eval
