#pragma once

// FLANN's LSH index for 32-byte binary features behind a pimpl: the FLANN
// headers live only in flann_lsh.cpp, because OpenCV's own flann headers
// break them when both are seen by one translation unit.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace ratvision::matching {

struct LshParams {
  int tables = 4;                  // hash tables
  int key_bits = 12;               // key size, bits
  int multi_probe = 0;             // multi-probe level (0 = only the query's own buckets)
  double rebuild_threshold = 0.0;  // > 1: rebuild when the size grows by this factor; else only add
};

/// Approximate Hamming nearest neighbours over rows of `bytes_per_row`
/// bytes. Rows are referenced, not copied: the memory passed to add() must
/// outlive the index and never move.
class FlannLsh {
 public:
  FlannLsh(const LshParams& params, size_t bytes_per_row);
  ~FlannLsh();
  FlannLsh(const FlannLsh&) = delete;
  FlannLsh& operator=(const FlannLsh&) = delete;

  /// Appends `rows` rows at `data`; they get the next point ids.
  void add(const uint8_t* data, size_t rows);
  size_t size() const { return size_; }
  /// For each of `rows` query rows, up to `knn` neighbours: ids[r] and
  /// dists[r] (Hamming, bits), nearest first.
  void knn(const uint8_t* queries, size_t rows, size_t knn, std::vector<std::vector<size_t>>& ids,
           std::vector<std::vector<unsigned int>>& dists) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  LshParams params_;
  size_t bytes_per_row_;
  size_t size_ = 0;
};

}  // namespace ratvision::matching
