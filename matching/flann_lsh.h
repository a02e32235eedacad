#pragma once

// LSH over 32-byte binary features, with the hash tables of OpenCV's bundled
// FLANN (cvflann::lsh::LshTable, the tables of cv::flann's LshIndex). The
// tables' key bits are drawn from cv::theRNG() when they are made; seeding it
// first makes them depend on the seed alone. The search is ours: it can stop
// at an id limit (only earlier rows are eligible) and returns distinct rows
// (a row sits in every table, and is a candidate once per table).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace ratvision::matching {

struct LshParams {
  int tables = 4;       // hash tables
  int key_bits = 12;    // key size, bits (1..32)
  int multi_probe = 0;  // multi-probe level (0 = only the query's own buckets)
  int seed = 0;         // seeds the tables' key bits (cv::setRNGSeed)
};

/// One neighbour: a stored row id and its Hamming distance.
struct LshNeighbour {
  uint32_t id = 0;
  int distance = 0;  // bits
};

/// Approximate Hamming nearest neighbours over 32-byte rows. The rows are
/// copied; each gets the next id. The tables are made once, in the
/// constructor, on the calling thread (cv::theRNG() is per thread; its state
/// is restored afterwards), so adding rows never rebuilds them and a store's
/// tables are the same whatever thread or order fills it.
class FlannLsh {
 public:
  explicit FlannLsh(const LshParams& params);
  ~FlannLsh();
  FlannLsh(const FlannLsh&) = delete;
  FlannLsh& operator=(const FlannLsh&) = delete;

  /// Appends `rows` rows of 32 bytes at `data`.
  void add(const uint8_t* data, size_t rows);
  size_t size() const { return rows_.size() / kRowBytes; }
  /// For each of `rows` query rows, its up to `knn` nearest distinct stored
  /// rows among the ids [0, limit) that share a probed bucket with it,
  /// nearest first (ties: lowest id). Rows with ids >= limit are never
  /// looked at, so the result is the one of an index holding rows [0, limit).
  std::vector<std::vector<LshNeighbour>> knn(const uint8_t* queries, size_t rows, size_t knn, size_t limit) const;

  static constexpr size_t kRowBytes = 32;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<uint8_t> rows_;  // the stored rows, kRowBytes each
};

}  // namespace ratvision::matching
