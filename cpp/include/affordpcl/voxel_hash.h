// Open-addressing hash from integer voxel coordinates to dense cell numbers.
//
// Voxel grids, texlets and area estimates all bucket points into cubic cells.
// std::unordered_map costs an allocation per cell; this table is one flat array,
// which keeps bucketing a 300k-point frame in the low milliseconds.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "affordpcl/cloud.h"

namespace affordpcl {

class VoxelHash {
 public:
  /// expected_cells sizes the table; it grows when it gets more than half full.
  VoxelHash(const Eigen::Vector3f& origin, float cell_size, std::size_t expected_cells)
      : origin_(origin), inverse_cell_(1.0f / cell_size) {
    std::size_t capacity = 64;
    while (capacity < 2 * expected_cells) capacity <<= 1;
    keys_.assign(capacity, kEmpty);
    values_.assign(capacity, -1);
  }

  /// Dense number (0, 1, 2, ... in order of first appearance) of the cell holding p.
  int cell_of(const Eigen::Vector3f& p) {
    const std::uint64_t key = pack(p);
    std::size_t slot = hash(key) & (keys_.size() - 1);
    while (keys_[slot] != kEmpty) {
      if (keys_[slot] == key) return values_[slot];
      slot = (slot + 1) & (keys_.size() - 1);
    }
    keys_[slot] = key;
    values_[slot] = static_cast<int>(count_++);
    if (2 * count_ > keys_.size()) grow();
    return static_cast<int>(count_ - 1);
  }

  std::size_t size() const { return count_; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  // 21 bits per axis: a cloud may span 2^20 cells on either side of the origin
  // (10 km at 1 cm). Beyond that keys would alias, so we refuse.
  std::uint64_t pack(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f q = (p - origin_) * inverse_cell_;
    auto axis = [](float v) {
      const double cell = std::floor(static_cast<double>(v));
      if (!(cell >= -(1 << 20) && cell < (1 << 20)))
        throw InvalidArgument("the cloud spans more than 2^20 cells of the requested size");
      return static_cast<std::uint64_t>(static_cast<std::int64_t>(cell) + (1 << 20));
    };
    return axis(q.x()) | (axis(q.y()) << 21) | (axis(q.z()) << 42);
  }

  static std::size_t hash(std::uint64_t key) {
    key ^= key >> 33;
    key *= 0xff51afd7ed558ccdULL;
    key ^= key >> 33;
    return static_cast<std::size_t>(key);
  }

  void grow() {
    // Swap in a table twice as large, then re-insert what the old one held.
    std::vector<std::uint64_t> old_keys(keys_.size() * 2, kEmpty);
    std::vector<int> old_values(keys_.size() * 2, -1);
    old_keys.swap(keys_);
    old_values.swap(values_);
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] == kEmpty) continue;
      std::size_t slot = hash(old_keys[i]) & (keys_.size() - 1);
      while (keys_[slot] != kEmpty) slot = (slot + 1) & (keys_.size() - 1);
      keys_[slot] = old_keys[i];
      values_[slot] = old_values[i];
    }
  }

  Eigen::Vector3f origin_;
  float inverse_cell_;
  std::vector<std::uint64_t> keys_;
  std::vector<int> values_;
  std::size_t count_ = 0;
};

}  // namespace affordpcl
