#include "datasets/npy.h"

#include <limits>

#include "common/error.h"

namespace ratvision::datasets {
namespace {

constexpr std::string_view kMagic = "\x93NUMPY";

// A cursor over the header dict, a Python literal as numpy writes it
// (numpy/lib/format.py): keys are quoted strings, values are strings,
// True/False or tuples of integers.
class DictParser {
 public:
  DictParser(std::string_view text, const std::string& where) : s_(text), where_(where) {}

  void skipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    skipSpace();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c, const char* field) {
    if (!eat(c)) fail(std::string("expected '") + c + "' in " + field);
  }
  std::string quoted(const char* field) {
    skipSpace();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"')) fail(std::string("expected a quoted string for ") + field);
    const char q = s_[i_++];
    const size_t end = s_.find(q, i_);
    if (end == std::string_view::npos) fail(std::string("unterminated string in ") + field);
    std::string out(s_.substr(i_, end - i_));
    i_ = end + 1;
    return out;
  }
  bool boolean(const char* field) {
    skipSpace();
    if (s_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    fail(std::string(field) + " must be True or False");
  }
  std::vector<uint64_t> tuple(const char* field) {
    expect('(', field);
    std::vector<uint64_t> out;
    while (!eat(')')) {
      skipSpace();
      uint64_t v = 0;
      size_t digits = 0;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') {
        if (v > (std::numeric_limits<uint64_t>::max() - 9) / 10) fail(std::string(field) + " has a dimension too large");
        v = v * 10 + static_cast<uint64_t>(s_[i_++] - '0');
        ++digits;
      }
      if (i_ < s_.size() && s_[i_] == 'L') ++i_;  // Python 2's long
      if (digits == 0) fail(std::string(field) + " must be a tuple of non-negative integers");
      out.push_back(v);
      if (!eat(',')) {
        expect(')', field);
        break;
      }
    }
    return out;
  }
  [[noreturn]] void fail(const std::string& what) const { throwInput(where_ + ": .npy header: " + what); }

 private:
  std::string_view s_;
  const std::string& where_;
  size_t i_ = 0;
};

uint64_t readLittle(std::string_view b, size_t at, size_t n) {
  uint64_t v = 0;
  for (size_t k = 0; k < n; ++k) v |= static_cast<uint64_t>(static_cast<unsigned char>(b[at + k])) << (8 * k);
  return v;
}

// Bytes per cell of a dtype the matrix reader takes, or 0.
size_t itemSize(const std::string& descr, const std::string& where) {
  if (descr == "|b1" || descr == "|u1" || descr == "|i1") return 1;
  if (descr.size() == 3 && (descr[1] == 'i' || descr[1] == 'u') &&
      (descr[2] == '2' || descr[2] == '4' || descr[2] == '8')) {
    if (descr[0] == '>') throwInput(where + ": dtype '" + descr + "' is big-endian; save it little-endian");
    if (descr[0] == '<' || descr[0] == '=') return static_cast<size_t>(descr[2] - '0');
  }
  throwInput(where + ": dtype (descr) '" + abbreviate(descr) +
             "' is not a boolean matrix (expected |b1, or an integer dtype of 0 and 1)");
}

}  // namespace

NpyHeader parseNpyHeader(std::string_view b, const std::string& where) {
  if (b.size() < 10 || b.substr(0, kMagic.size()) != kMagic) throwInput(where + ": not a .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(b[6]);
  if (major < 1 || major > 3) throwInput(where + ": .npy format version " + std::to_string(major) + " is not 1, 2 or 3");
  const size_t len_bytes = major == 1 ? 2 : 4;
  if (b.size() < 8 + len_bytes) throwInput(where + ": .npy header length is cut off");
  const uint64_t header_len = readLittle(b, 8, len_bytes);
  NpyHeader h;
  h.data_offset = 8 + len_bytes + header_len;
  if (header_len > b.size() - 8 - len_bytes) {
    throwInput(where + ": .npy header length " + std::to_string(header_len) + " is beyond the file (" +
               std::to_string(b.size()) + " bytes)");
  }
  DictParser p(b.substr(8 + len_bytes, header_len), where);
  bool has_descr = false, has_order = false, has_shape = false;
  p.expect('{', "the header dict");
  while (!p.eat('}')) {
    const std::string key = p.quoted("a key");
    p.expect(':', "the header dict");
    if (key == "descr") {
      h.descr = p.quoted("'descr'");  // a structured dtype (a list) is refused here too
      has_descr = true;
    } else if (key == "fortran_order") {
      h.fortran_order = p.boolean("'fortran_order'");
      has_order = true;
    } else if (key == "shape") {
      h.shape = p.tuple("'shape'");
      has_shape = true;
    } else {
      p.fail("unknown key '" + abbreviate(key) + "' (expected 'descr', 'fortran_order', 'shape')");
    }
    if (!p.eat(',')) {
      p.expect('}', "the header dict");
      break;
    }
  }
  if (!has_descr) p.fail("no 'descr'");
  if (!has_order) p.fail("no 'fortran_order'");
  if (!has_shape) p.fail("no 'shape'");
  return h;
}

BoolMatrix parseNpyBoolMatrix(std::string_view b, const std::string& where) {
  const NpyHeader h = parseNpyHeader(b, where);
  const size_t item = itemSize(h.descr, where);
  if (h.shape.size() != 2) {
    throwInput(where + ": 'shape' has " + std::to_string(h.shape.size()) + " dimensions; expected a 2-D matrix");
  }
  BoolMatrix m;
  m.rows = h.shape[0];
  m.cols = h.shape[1];
  const uint64_t available = b.size() - h.data_offset;
  if (m.cols != 0 && m.rows > available / m.cols / item) {
    throwInput(where + ": data is shorter than 'shape' (" + std::to_string(m.rows) + ", " + std::to_string(m.cols) +
               ") says (" + std::to_string(available) + " bytes)");
  }
  const uint64_t n = m.rows * m.cols;
  if (n * item != available) {
    throwInput(where + ": data has " + std::to_string(available) + " bytes; 'shape' (" + std::to_string(m.rows) + ", " +
               std::to_string(m.cols) + ") of '" + h.descr + "' needs " + std::to_string(n * item));
  }
  m.cells.resize(n);
  for (uint64_t k = 0; k < n; ++k) {
    const uint64_t v = readLittle(b, h.data_offset + k * item, item);
    // File cell k is (k / cols, k % cols) in C order and (k % rows, k / rows) in Fortran order.
    const uint64_t r = h.fortran_order ? k % m.rows : k / m.cols;
    const uint64_t c = h.fortran_order ? k / m.rows : k % m.cols;
    if (v > 1) {
      throwInput(where + ": cell [" + std::to_string(r) + "][" + std::to_string(c) + "] is " +
                 (item == 1 || h.descr[1] == 'u' ? std::to_string(v) : std::to_string(static_cast<int64_t>(v))) +
                 "; expected 0 or 1");
    }
    m.cells[r * m.cols + c] = static_cast<uint8_t>(v);
  }
  return m;
}

}  // namespace ratvision::datasets
