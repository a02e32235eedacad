// VPR_Tutorial's GT.npz (np.savez of GThard and GTsoft): a zip of .npy files.

#include <zip.h>

#include <memory>
#include <optional>

#include "common/error.h"
#include "common/file_io.h"
#include "datasets/gt_formats.h"
#include "datasets/npy.h"

namespace ratvision::datasets {
namespace {

struct ZipCloser {
  void operator()(zip_t* z) const { zip_discard(z); }
};
struct ZipFileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

// Header room beyond the cells: numpy pads the header to a multiple of 64 bytes.
constexpr uint64_t kHeaderRoom = 1 << 16;

// The bytes of entry `name`, nullopt when absent. An entry larger than a
// matrix of max_cells 8-byte cells is refused before it is read (a zip bomb,
// or a matrix of the wrong size).
std::optional<std::string> readEntry(zip_t* z, const std::string& path, const char* name, uint64_t max_cells) {
  const std::string where = path + ": " + name;
  const zip_int64_t index = zip_name_locate(z, name, 0);
  if (index < 0) return std::nullopt;
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(z, static_cast<zip_uint64_t>(index), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE)) {
    throwInput(where + ": cannot read the zip entry's size (" + zip_strerror(z) + ")");
  }
  if (st.size > max_cells * 8 + kHeaderRoom) {
    throwInput(where + ": " + std::to_string(st.size) + " bytes is too large for the folders' " +
               std::to_string(max_cells) + " (ref, query) cells");
  }
  std::unique_ptr<zip_file_t, ZipFileCloser> f(zip_fopen_index(z, static_cast<zip_uint64_t>(index), 0));
  if (!f) throwInput(where + ": cannot open the zip entry (" + zip_strerror(z) + ")");
  std::string bytes(st.size, '\0');
  zip_uint64_t got = 0;
  while (got < st.size) {
    const zip_int64_t n = zip_fread(f.get(), bytes.data() + got, st.size - got);
    if (n < 0) throwInput(where + ": cannot read the zip entry (" + zip_file_strerror(f.get()) + ")");
    if (n == 0) break;
    got += static_cast<zip_uint64_t>(n);
  }
  if (got != st.size) throwInput(where + ": the zip entry is cut off");
  return bytes;
}

BoolMatrix matrixOf(const std::string& bytes, const std::string& path, const char* name, size_t num_refs,
                    size_t num_queries) {
  const std::string where = path + ": " + name;
  BoolMatrix m = parseNpyBoolMatrix(bytes, where);
  if (m.rows != num_refs || m.cols != num_queries) {
    throwInput(where + ": shape (" + std::to_string(m.rows) + ", " + std::to_string(m.cols) +
               ") is not (references, queries) = (" + std::to_string(num_refs) + ", " + std::to_string(num_queries) +
               ") of the folders");
  }
  return m;
}

}  // namespace

GroundTruth loadVprTutorialNpz(const std::filesystem::path& path, size_t num_queries, size_t num_refs) {
  const std::string p = path.string();
  requireRegularFile(path, ErrorKind::kInput);
  int err = 0;
  std::unique_ptr<zip_t, ZipCloser> z(zip_open(p.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &err));
  if (!z) {
    zip_error_t e;
    zip_error_init_with_code(&e, err);
    const std::string why = zip_error_strerror(&e);
    zip_error_fini(&e);
    throwInput(p + ": cannot read the .npz (zip) file (" + why + ")");
  }
  const uint64_t cells = static_cast<uint64_t>(num_refs) * num_queries;
  const auto hard_bytes = readEntry(z.get(), p, "GThard.npy", cells);
  if (!hard_bytes) throwInput(p + ": no GThard.npy (VPR_Tutorial's hard ground truth) in the .npz file");
  const BoolMatrix hard = matrixOf(*hard_bytes, p, "GThard.npy", num_refs, num_queries);
  std::optional<BoolMatrix> soft;
  if (const auto soft_bytes = readEntry(z.get(), p, "GTsoft.npy", cells)) {
    soft = matrixOf(*soft_bytes, p, "GTsoft.npy", num_refs, num_queries);
  }
  GroundTruth gt(num_queries, num_refs);
  for (size_t r = 0; r < num_refs; ++r) {
    for (size_t q = 0; q < num_queries; ++q) {
      const bool h = hard.at(r, q);
      if (h || (soft && soft->at(r, q))) gt.add(static_cast<uint32_t>(q), static_cast<uint32_t>(r), h);
    }
  }
  if (gt.numHardPairs() == 0) throwInput(p + ": GThard.npy has no true cell; recall needs hard pairs");
  return gt;
}

}  // namespace ratvision::datasets
