#pragma once

// The field's ground-truth files, written by the tests themselves: .npy bytes,
// .npz (zip) archives with libzip, MATLAB dbStruct files with matio.

#include <matio.h>
#include <zip.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/temp_dir.h"

namespace ratvision::testing {

/// .npy bytes (format 1.0, or 2.0 when version2): the header dict as given
/// (e.g. "{'descr': '|b1', 'fortran_order': False, 'shape': (2, 3), }") padded
/// as numpy pads it, then data.
inline std::string npyBytes(const std::string& dict, const std::string& data, bool version2 = false) {
  const size_t prefix = version2 ? 12 : 10;
  std::string header = dict;
  while ((prefix + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(version2 ? 2 : 1);
  out += '\0';
  const size_t n = header.size();
  for (size_t k = 0; k < (version2 ? 4u : 2u); ++k) out += static_cast<char>((n >> (8 * k)) & 0xFF);
  return out + header + data;
}

/// A rows x cols |b1 matrix as .npy bytes, from cells[r][c] (C order, or
/// Fortran order when fortran).
inline std::string boolNpy(const std::vector<std::vector<int>>& cells, bool fortran = false) {
  const size_t rows = cells.size(), cols = rows ? cells[0].size() : 0;
  std::string data;
  if (fortran) {
    for (size_t c = 0; c < cols; ++c)
      for (size_t r = 0; r < rows; ++r) data += static_cast<char>(cells[r][c]);
  } else {
    for (const auto& row : cells)
      for (int v : row) data += static_cast<char>(v);
  }
  return npyBytes("{'descr': '|b1', 'fortran_order': " + std::string(fortran ? "True" : "False") + ", 'shape': (" +
                      std::to_string(rows) + ", " + std::to_string(cols) + "), }",
                  data);
}

/// A zip at tmpRoot()/name holding the (entry name, bytes) pairs, deflated
/// when compress (np.savez_compressed) and stored otherwise (np.savez).
inline fs::path writeNpz(const std::string& name, const std::vector<std::pair<std::string, std::string>>& entries,
                         bool compress = false) {
  const fs::path p = tmpRoot() / name;
  fs::create_directories(p.parent_path());
  fs::remove(p);
  int err = 0;
  zip_t* z = zip_open(p.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  EXPECT_NE(z, nullptr) << "zip_open " << err;
  if (!z) return p;
  for (const auto& [entry, bytes] : entries) {
    // libzip reads the buffer at zip_close, while `entries` still lives.
    zip_source_t* src = zip_source_buffer(z, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(z, entry.c_str(), src, ZIP_FL_OVERWRITE);
    EXPECT_GE(index, 0) << zip_strerror(z);
    zip_set_file_compression(z, static_cast<zip_uint64_t>(index), compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  EXPECT_EQ(zip_close(z), 0);
  return p;
}

/// The fields of a dbStruct file; names empty to leave dbImage / qImage out.
struct DbStructSpec {
  std::vector<std::pair<double, double>> utm_db, utm_q;  // (easting, northing)
  double pos_dist_thr = 25;
  std::vector<std::string> db_image, q_image;
  bool transpose = false;  // utm as N x 2 instead of 2 x N
};

inline matvar_t* matUtm(const char* name, const std::vector<std::pair<double, double>>& utm, bool transpose) {
  std::vector<double> data;
  const size_t n = utm.size();
  if (transpose) {  // N x 2, column-major: all eastings, then all northings
    for (const auto& u : utm) data.push_back(u.first);
    for (const auto& u : utm) data.push_back(u.second);
  } else {
    for (const auto& u : utm) {
      data.push_back(u.first);
      data.push_back(u.second);
    }
  }
  size_t dims[2] = {transpose ? n : 2, transpose ? 2 : n};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), 0);
}

inline matvar_t* matNames(const char* name, const std::vector<std::string>& names) {
  size_t dims[2] = {names.size(), 1};
  matvar_t* cell = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
  for (size_t i = 0; i < names.size(); ++i) {
    size_t d[2] = {1, names[i].size()};
    Mat_VarSetCell(cell, static_cast<int>(i),
                   Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, d, const_cast<char*>(names[i].data()), 0));
  }
  return cell;
}

/// A MATLAB v5 file tmpRoot()/name with the struct `var` (dbStruct) of spec.
inline fs::path writeDbStruct(const std::string& name, const DbStructSpec& s, const char* var = "dbStruct") {
  const fs::path p = tmpRoot() / name;
  fs::create_directories(p.parent_path());
  fs::remove(p);
  mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
  EXPECT_NE(mat, nullptr);
  const char* fields[] = {"whichSet", "dbImage", "utmDb", "qImage", "utmQ", "posDistThr"};
  size_t one[2] = {1, 1};
  matvar_t* st = Mat_VarCreateStruct(var, 2, one, fields, 6);
  size_t wd[2] = {1, 4};
  Mat_VarSetStructFieldByName(st, "whichSet", 0, Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, wd, const_cast<char*>("test"), 0));
  if (!s.db_image.empty()) Mat_VarSetStructFieldByName(st, "dbImage", 0, matNames(nullptr, s.db_image));
  Mat_VarSetStructFieldByName(st, "utmDb", 0, matUtm(nullptr, s.utm_db, s.transpose));
  if (!s.q_image.empty()) Mat_VarSetStructFieldByName(st, "qImage", 0, matNames(nullptr, s.q_image));
  Mat_VarSetStructFieldByName(st, "utmQ", 0, matUtm(nullptr, s.utm_q, s.transpose));
  double thr = s.pos_dist_thr;
  Mat_VarSetStructFieldByName(st, "posDistThr", 0, Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &thr, 0));
  EXPECT_EQ(Mat_VarWrite(mat, st, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(st);
  Mat_Close(mat);
  return p;
}

}  // namespace ratvision::testing
