#include "matching/flann_lsh.h"

#include <algorithm>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/flann/lsh_table.h>

#include "common/error.h"

namespace ratvision::matching {
namespace {

using Table = cvflann::lsh::LshTable<unsigned char>;

// The XOR masks of the buckets probed around a key: every mask with at most
// `level` of the key's bits set (the buckets cv::flann's LshIndex visits).
void xorMasks(uint32_t mask, int lowest_bit, int level, std::vector<uint32_t>& out) {
  out.push_back(mask);
  if (level == 0) return;
  for (int b = lowest_bit - 1; b >= 0; --b) xorMasks(mask | (uint32_t{1} << b), b, level - 1, out);
}

bool nearer(const LshNeighbour& a, const LshNeighbour& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.id < b.id);
}

// Keeps `top` the k nearest distinct rows seen, ascending. A row met again
// (from another table) has the same distance, so lower_bound finds it.
void offer(std::vector<LshNeighbour>& top, size_t k, LshNeighbour n) {
  if (top.size() == k && !nearer(n, top.back())) return;
  const auto at = std::lower_bound(top.begin(), top.end(), n, nearer);
  if (at != top.end() && at->id == n.id) return;
  top.insert(at, n);
  if (top.size() > k) top.pop_back();
}

__attribute__((always_inline)) inline int hamming(const uint8_t* a, const uint8_t* b) {
  uint64_t x[4], y[4];
  std::memcpy(x, a, sizeof x);
  std::memcpy(y, b, sizeof y);
  return __builtin_popcountll(x[0] ^ y[0]) + __builtin_popcountll(x[1] ^ y[1]) +
         __builtin_popcountll(x[2] ^ y[2]) + __builtin_popcountll(x[3] ^ y[3]);
}

struct Search {
  const std::vector<Table>& tables;
  const std::vector<uint32_t>& masks;
  const uint8_t* rows;
  size_t k;
  size_t limit;
};

__attribute__((always_inline)) inline void searchBody(const Search& s, const uint8_t* q,
                                                      std::vector<LshNeighbour>& top) {
  for (const Table& table : s.tables) {
    const size_t key = table.getKey(q);
    for (uint32_t mask : s.masks) {
      const cvflann::lsh::Bucket* bucket = table.getBucketFromKey(static_cast<cvflann::lsh::BucketKey>(key ^ mask));
      if (bucket == nullptr) continue;
      for (const uint32_t id : *bucket) {
        if (id >= s.limit) break;  // ids ascend in a bucket (rows are added in id order)
        offer(top, s.k, {id, hamming(q, s.rows + id * FlannLsh::kRowBytes)});
      }
    }
  }
}

// The same loop compiled with the popcnt instruction, used after a CPU check.
__attribute__((target("popcnt"))) void searchPopcnt(const Search& s, const uint8_t* q,
                                                    std::vector<LshNeighbour>& top) {
  searchBody(s, q, top);
}
void searchGeneric(const Search& s, const uint8_t* q, std::vector<LshNeighbour>& top) { searchBody(s, q, top); }

const bool kHasPopcnt = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("popcnt") != 0;
}();

// Restores the calling thread's cv::theRNG() when the tables are made.
struct RngRestore {
  cv::RNG saved = cv::theRNG();
  ~RngRestore() { cv::theRNG() = saved; }
};

}  // namespace

struct FlannLsh::Impl {
  std::vector<Table> tables;
  std::vector<uint32_t> masks;
};

FlannLsh::FlannLsh(const LshParams& params) : impl_(std::make_unique<Impl>()) {
  if (params.tables < 1 || params.key_bits < 1 || params.key_bits > 32 || params.multi_probe < 0 ||
      params.multi_probe > params.key_bits)
    throwConfig("LSH: tables " + std::to_string(params.tables) + ", key_bits " + std::to_string(params.key_bits) +
                ", multi_probe " + std::to_string(params.multi_probe) +
                ": need tables >= 1, key_bits in [1, 32], multi_probe in [0, key_bits]");
  {
    const RngRestore restore;
    cv::setRNGSeed(params.seed);
    impl_->tables.reserve(static_cast<size_t>(params.tables));
    for (int t = 0; t < params.tables; ++t)
      impl_->tables.emplace_back(static_cast<unsigned>(kRowBytes), static_cast<unsigned>(params.key_bits));
  }
  xorMasks(0, params.key_bits, params.multi_probe, impl_->masks);
}

FlannLsh::~FlannLsh() = default;

void FlannLsh::add(const uint8_t* data, size_t rows) {
  if (rows == 0) return;
  if (size() + rows > UINT32_MAX) throwInput("LSH: more than 2^32 - 1 stored features");
  const auto first = static_cast<uint32_t>(size());
  rows_.insert(rows_.end(), data, data + rows * kRowBytes);
  for (Table& table : impl_->tables)
    for (size_t r = 0; r < rows; ++r) table.add(first + static_cast<uint32_t>(r), data + r * kRowBytes);
}

std::vector<std::vector<LshNeighbour>> FlannLsh::knn(const uint8_t* queries, size_t rows, size_t knn,
                                                     size_t limit) const {
  std::vector<std::vector<LshNeighbour>> out(rows);
  if (knn == 0) return out;
  const Search s{impl_->tables, impl_->masks, rows_.data(), knn, std::min(limit, size())};
  for (size_t r = 0; r < rows; ++r) {
    out[r].reserve(knn + 1);
    (kHasPopcnt ? searchPopcnt : searchGeneric)(s, queries + r * kRowBytes, out[r]);
  }
  return out;
}

}  // namespace ratvision::matching
