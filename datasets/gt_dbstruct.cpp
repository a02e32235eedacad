// MATLAB dbStruct ground truth (NetVLAD's Pittsburgh 250k and Tokyo 24/7,
// SeqNet's .db files), read with matio.

#include <matio.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "common/error.h"
#include "datasets/gt_formats.h"

namespace ratvision::datasets {
namespace {

// matio reports through a log function; its default one prints to stderr and
// aborts on errors. Library code never prints: keep the last message for ours.
thread_local std::string last_matio_message;
void quietLog(int, char* message) { last_matio_message = message ? message : ""; }
void silenceMatio() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("ratvision", quietLog); });
}

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

std::string why() { return last_matio_message.empty() ? "" : " (" + abbreviate(last_matio_message) + ")"; }

// The cells of a real numeric array as doubles, column-major as MATLAB keeps them.
std::vector<double> numbers(const matvar_t* v, const std::string& where) {
  if (v->isComplex || !v->data) throwInput(where + " is not a real numeric array");
  size_t n = 1;
  for (int k = 0; k < v->rank; ++k) n *= v->dims[k];
  std::vector<double> out(n);
  auto copy = [&](auto* data) {
    for (size_t i = 0; i < n; ++i) out[i] = static_cast<double>(data[i]);
  };
  switch (v->class_type) {
    case MAT_C_DOUBLE: copy(static_cast<const double*>(v->data)); break;
    case MAT_C_SINGLE: copy(static_cast<const float*>(v->data)); break;
    case MAT_C_INT32: copy(static_cast<const int32_t*>(v->data)); break;
    case MAT_C_UINT32: copy(static_cast<const uint32_t*>(v->data)); break;
    case MAT_C_INT64: copy(static_cast<const int64_t*>(v->data)); break;
    case MAT_C_UINT8: copy(static_cast<const uint8_t*>(v->data)); break;
    case MAT_C_INT16: copy(static_cast<const int16_t*>(v->data)); break;
    case MAT_C_UINT16: copy(static_cast<const uint16_t*>(v->data)); break;
    default: throwInput(where + " is not a real numeric array");
  }
  for (double x : out) {
    if (!std::isfinite(x)) throwInput(where + " has a value that is not a finite number");
  }
  return out;
}

const matvar_t* field(matvar_t* s, const std::string& path, const char* name, bool required) {
  matvar_t* v = Mat_VarGetStructFieldByName(s, name, 0);
  if (!v && required) throwInput(path + ": dbStruct has no field " + name);
  return v;
}

// utmDb / utmQ: 2 x N (NetVLAD's layout), or N x 2 when N != 2.
std::vector<Pose2> utm(matvar_t* s, const std::string& path, const char* name) {
  const matvar_t* v = field(s, path, name, true);
  const std::string where = path + ": dbStruct." + name;
  const std::vector<double> x = numbers(v, where);
  if (v->rank != 2 || (v->dims[0] != 2 && v->dims[1] != 2)) {
    throwInput(where + " must be 2 x N (easting; northing in metres), got " +
               (v->rank == 2 ? std::to_string(v->dims[0]) + " x " + std::to_string(v->dims[1])
                             : std::to_string(v->rank) + " dimensions"));
  }
  const bool rows_of_two = v->dims[0] == 2;  // column j is (x, y)
  const size_t n = rows_of_two ? v->dims[1] : v->dims[0];
  std::vector<Pose2> out(n);
  for (size_t j = 0; j < n; ++j) {
    out[j].x = rows_of_two ? x[2 * j] : x[j];
    out[j].y = rows_of_two ? x[2 * j + 1] : x[n + j];
  }
  return out;
}

std::string text(const matvar_t* v) {
  if (!v || v->class_type != MAT_C_CHAR || !v->data) return {};
  size_t n = 1;
  for (int k = 0; k < v->rank; ++k) n *= v->dims[k];
  std::string s;
  if (v->data_type == MAT_T_UINT16 || v->data_type == MAT_T_UTF16) {
    for (size_t i = 0; i < n; ++i) s += static_cast<char>(static_cast<const uint16_t*>(v->data)[i] & 0x7F);
  } else {
    s.assign(static_cast<const char*>(v->data), n);
  }
  return s;
}

// dbImage / qImage as the file names (last path component) of n entries;
// empty when absent or empty.
std::vector<std::string> names(matvar_t* s, const std::string& path, const char* name, size_t n) {
  matvar_t* v = Mat_VarGetStructFieldByName(s, name, 0);
  if (!v || v->nbytes == 0) return {};
  const std::string where = path + ": dbStruct." + name;
  if (v->class_type != MAT_C_CELL) throwInput(where + " is not a cell array of file names");
  size_t count = 1;
  for (int k = 0; k < v->rank; ++k) count *= v->dims[k];
  if (count != n) {
    throwInput(where + " has " + std::to_string(count) + " names for " + std::to_string(n) + " UTM positions");
  }
  std::vector<std::string> out(n);
  for (size_t i = 0; i < n; ++i) {
    std::string t = text(Mat_VarGetCell(v, static_cast<int>(i)));
    if (t.empty()) throwInput(where + " entry " + std::to_string(i + 1) + " is not a file name");
    const size_t slash = t.find_last_of("/\\");
    out[i] = slash == std::string::npos ? t : t.substr(slash + 1);
  }
  return out;
}

// The dbStruct position of each folder image: by name when the field has names, else by order.
std::vector<Pose2> positionsOf(const std::vector<Pose2>& utm, const std::vector<std::string>& entry_names,
                               const std::vector<std::string>& folder, const std::string& path, const char* field,
                               bool* by_name) {
  const std::string where = path + ": dbStruct." + field;
  if (entry_names.empty()) {
    *by_name = false;
    if (utm.size() != folder.size()) {
      throwInput(where + " has no image names, and its " + std::to_string(utm.size()) +
                 " positions do not match the folder's " + std::to_string(folder.size()) + " images");
    }
    return utm;
  }
  *by_name = true;
  std::unordered_map<std::string, size_t> index;
  for (size_t i = 0; i < entry_names.size(); ++i) {
    if (!index.emplace(entry_names[i], i).second) {
      throwInput(where + " names '" + abbreviate(entry_names[i]) + "' twice (entries " +
                 std::to_string(index[entry_names[i]] + 1) + " and " + std::to_string(i + 1) + ")");
    }
  }
  std::vector<Pose2> out(folder.size());
  for (size_t i = 0; i < folder.size(); ++i) {
    const auto it = index.find(folder[i]);
    if (it == index.end()) throwInput(where + " has no entry for the folder's image '" + abbreviate(folder[i]) + "'");
    out[i] = utm[it->second];
  }
  return out;
}

}  // namespace

GroundTruth loadDbStruct(const std::filesystem::path& file, const std::vector<std::string>& ref_names,
                         const std::vector<std::string>& query_names, double radius, DbStructInfo* info) {
  silenceMatio();
  const std::string path = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throwInput(path + ": dbStruct file does not exist");
  last_matio_message.clear();
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throwInput(path + ": not a MATLAB .mat file" + why());
  std::unique_ptr<matvar_t, VarFreer> s(Mat_VarRead(mat.get(), "dbStruct"));
  if (!s) throwInput(path + ": no variable dbStruct" + why());
  if (s->class_type != MAT_C_STRUCT) throwInput(path + ": dbStruct is not a struct");
  const std::vector<Pose2> db = utm(s.get(), path, "utmDb");
  const std::vector<Pose2> q = utm(s.get(), path, "utmQ");
  double thr = radius;
  if (radius <= 0) {
    const std::vector<double> t = numbers(field(s.get(), path, "posDistThr", true), path + ": dbStruct.posDistThr");
    if (t.size() != 1 || !(t[0] > 0)) throwInput(path + ": dbStruct.posDistThr must be one positive number (metres)");
    thr = t[0];
  }
  bool db_by_name = false, q_by_name = false;
  const std::vector<Pose2> refs =
      positionsOf(db, names(s.get(), path, "dbImage", db.size()), ref_names, path, "dbImage", &db_by_name);
  const std::vector<Pose2> queries =
      positionsOf(q, names(s.get(), path, "qImage", q.size()), query_names, path, "qImage", &q_by_name);
  GroundTruth gt = pairsWithinRadius(queries, refs, thr);
  if (gt.numPairs() == 0) {
    throwInput(path + ": no query is within posDistThr " + std::to_string(thr) + " m of a reference");
  }
  if (info) *info = {thr, db_by_name && q_by_name};
  return gt;
}

}  // namespace ratvision::datasets
