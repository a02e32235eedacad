// tests/mutations.txt stays applicable: every mutation's text occurs
// exactly once in its file, so scripts/mutate can apply each of them (a
// refactor that moves or reindents the text shows up here, not as a
// mutation that silently no longer applies).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string unescape(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size() && s[i + 1] == 'n') {
      out += '\n';
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

size_t occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MutationsList, EveryMutationAppliesExactlyOnce) {
  const std::string root = RATVISION_SOURCE_DIR;
  std::istringstream list(slurp(root + "/tests/mutations.txt"));
  std::string line;
  size_t number = 0, mutations = 0;
  while (std::getline(list, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const size_t t1 = line.find('\t'), t2 = line.find('\t', t1 + 1);
    ASSERT_NE(t2, std::string::npos) << "tests/mutations.txt:" << number << ": fewer than three fields";
    const std::string file = line.substr(0, t1), text = unescape(line.substr(t1 + 1, t2 - t1 - 1));
    EXPECT_EQ(occurrences(slurp(root + "/" + file), text), 1u) << "tests/mutations.txt:" << number << ": " << file;
    ++mutations;
  }
  EXPECT_GT(mutations, 400u);
}

}  // namespace
