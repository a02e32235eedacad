#pragma once

// The field's ground-truth files for two traversals (docs/ground-truth.md):
// VPR_Tutorial's GT.npz, MATLAB dbStruct files (Pittsburgh 250k, Tokyo 24/7,
// SeqNet), Berton's @utm_east@utm_north@ file names, and positions CSVs of
// both traversals. Every reader returns GroundTruth(num_queries, num_refs).

#include <filesystem>
#include <string>
#include <vector>

#include "common/types.h"
#include "datasets/ground_truth.h"

namespace ratvision::datasets {

/// The radius of the field's two-traversal benchmarks (Pittsburgh's and
/// Tokyo 24/7's posDistThr, Berton's positive_dist_threshold), metres.
constexpr double kFieldRadius = 25.0;

/// VPR_Tutorial's GT.npz: a zip holding GThard.npy and optionally GTsoft.npy,
/// boolean [num_refs, num_queries] matrices. A GThard cell is a hard pair, a
/// GTsoft cell not in GThard a soft-only pair. Input errors name the file and
/// the array: not a zip, no GThard.npy, a bad .npy header or dtype, a shape
/// other than (num_refs, num_queries) (both shapes given), no hard pair.
GroundTruth loadVprTutorialNpz(const std::filesystem::path& path, size_t num_queries, size_t num_refs);

/// What loadDbStruct found, for results.json.
struct DbStructInfo {
  double radius = 0;            // metres: posDistThr, or the radius given
  bool matched_by_name = false;  // dbImage/qImage names mapped to the folders' images
};

/// A MATLAB (v5 or v7.3) file with a struct `dbStruct` holding utmDb (2 x
/// N_db), utmQ (2 x N_q) in metres, posDistThr (metres) and optionally
/// dbImage / qImage (cell arrays of file names). (q, r) is a hard pair when
/// the UTM distance is <= posDistThr, or <= radius when radius > 0.
///
/// ref_names / query_names are the folders' file names in their order. When
/// dbImage (qImage) is there, each folder image is looked up by its file name
/// (the entry's last path component) and an image missing from it is an
/// input error naming the image and the field; entries without an image are
/// left out (a folder may hold a subset). Without the names the folder must
/// hold exactly N_db (N_q) images, taken in the folder's order.
GroundTruth loadDbStruct(const std::filesystem::path& path, const std::vector<std::string>& ref_names,
                         const std::vector<std::string>& query_names, double radius, DbStructInfo* info = nullptr);

/// The UTM easting and northing (x, y, metres) in the names of Berton's
/// layout, "@utm_east@utm_north@...": one per file (a path or a name; the
/// message names it when its name has no two numbers after '@').
std::vector<Pose2> utmFromBertonNames(const std::vector<std::string>& files);

/// Two traversals' positions: (q, r) is a hard pair when the positions are
/// within radius metres.
GroundTruth pairsWithinRadius(const std::vector<Pose2>& queries, const std::vector<Pose2>& refs, double radius);

/// Positions of the two traversals from `frame,x,y` CSVs in metres, or
/// `frame,lat,lon` in degrees when the header names lat and lon (then
/// projected to metres, equirectangular about the mean latitude of both).
struct TraversalPositions {
  std::vector<Pose2> refs, queries;
  bool lat_lon = false;
};
/// Input errors name the file (and line): as loadPositions, a header of lat,lon
/// in one file and not the other, a latitude beyond +-90 or longitude beyond
/// +-180.
TraversalPositions loadTraversalPositions(const std::filesystem::path& ref_file, size_t num_refs,
                                          const std::filesystem::path& query_file, size_t num_queries);

/// Whether a CSV's header line (its first non-blank line) names lat and lon
/// columns ("lat"/"latitude", "lon"/"lng"/"longitude", any case).
bool hasLatLonHeader(const std::filesystem::path& path);

}  // namespace ratvision::datasets
