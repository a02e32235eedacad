#pragma once

// NumPy's .npy format (format version 1.0, 2.0 and 3.0), only as far as the
// ground-truth readers need it: a 2-D matrix of booleans or 0/1 integers.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ratvision::datasets {

/// What a .npy header says: the dict {'descr': ..., 'fortran_order': ...,
/// 'shape': (...)} and where the data begins.
struct NpyHeader {
  std::string descr;          // e.g. "|b1", "<i8"
  bool fortran_order = false;  // column-major data
  std::vector<uint64_t> shape;
  size_t data_offset = 0;     // bytes from the start of the file
};

/// Parses the magic, version and header dict of .npy bytes. Throws an input
/// error "WHERE: ..." naming the field at fault (magic, version, header
/// length, 'descr', 'fortran_order', 'shape').
NpyHeader parseNpyHeader(std::string_view bytes, const std::string& where);

/// A rows x cols matrix of 0/1 cells, row-major whatever the file's order.
struct BoolMatrix {
  uint64_t rows = 0, cols = 0;
  std::vector<uint8_t> cells;  // cells[r * cols + c], each 0 or 1
  bool at(uint64_t r, uint64_t c) const { return cells[r * cols + c] != 0; }
};

/// Reads .npy bytes holding a 2-D matrix of dtype |b1 (bool), or an integer
/// dtype (|u1, |i1, <i2 ... <u8) whose cells are 0 or 1. Input errors name
/// WHERE and the field: a dtype that is neither, a big-endian integer, a
/// shape of other than 2 dimensions, data shorter or longer than the shape
/// says, a cell that is not 0 or 1 (with its row and column).
BoolMatrix parseNpyBoolMatrix(std::string_view bytes, const std::string& where);

}  // namespace ratvision::datasets
