// The only translation unit that includes FLANN (see flann_lsh.h); no
// OpenCV header may come before it.
#include "matching/flann_lsh.h"

// FLANN's Hamming distance uses __builtin_popcountll; without this it is a
// software bit count (3-4x slower). Every x86-64 CPU since 2008 has popcnt.
#if defined(__x86_64__)
#pragma GCC target("popcnt")
#endif

#include <flann/flann.hpp>

namespace ratvision::matching {

struct FlannLsh::Impl {
  std::unique_ptr<flann::Index<flann::Hamming<unsigned char>>> index;
};

FlannLsh::FlannLsh(const LshParams& params, size_t bytes_per_row)
    : impl_(std::make_unique<Impl>()), params_(params), bytes_per_row_(bytes_per_row) {}

FlannLsh::~FlannLsh() = default;

void FlannLsh::add(const uint8_t* data, size_t rows) {
  if (rows == 0) return;
  // FLANN takes a non-const pointer but only reads the rows.
  flann::Matrix<unsigned char> m(const_cast<uint8_t*>(data), rows, bytes_per_row_);
  if (!impl_->index) {
    impl_->index = std::make_unique<flann::Index<flann::Hamming<unsigned char>>>(
        m, flann::LshIndexParams(static_cast<unsigned>(params_.tables), static_cast<unsigned>(params_.key_bits),
                                 static_cast<unsigned>(params_.multi_probe)));
    impl_->index->buildIndex();
  } else {
    impl_->index->addPoints(m, static_cast<float>(params_.rebuild_threshold));
  }
  size_ += rows;
}

void FlannLsh::knn(const uint8_t* queries, size_t rows, size_t knn, std::vector<std::vector<size_t>>& ids,
                   std::vector<std::vector<unsigned int>>& dists) const {
  ids.assign(rows, {});
  dists.assign(rows, {});
  if (rows == 0 || !impl_->index || knn == 0) return;
  flann::Matrix<unsigned char> q(const_cast<uint8_t*>(queries), rows, bytes_per_row_);
  flann::SearchParams search;
  search.cores = 1;
  impl_->index->knnSearch(q, ids, dists, knn, search);
}

}  // namespace ratvision::matching
