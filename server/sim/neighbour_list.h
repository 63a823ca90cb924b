// Per-particle neighbour lists, built once per sub-step by the density pass (density_stage.cpp)
// and read by every later pair loop of that sub-step: the forces (force_stage.cpp) and any
// iteration over the same positions (DFSPH's solves may read them through the same interface).
// The density pass meets every candidate of the 27 cells anyway; it keeps the ~15% of them that
// lie within h, so a later pass touches the ~33 neighbours of a particle instead of its ~200
// candidates (docs/performance.md).
//
// Indices are into one index space over the fluid and its wall ghosts:
//   [0, fluid_count())                   fluid particles, in grid order (Particles, FluidFields)
//   [fluid_count(), dummy())             wall ghosts: ghost k is fluid_count() + k (WallGhosts)
//   dummy() = fluid_count() + ghost_count()  padding, never a neighbour
// Each list holds every j with |x_i - x_j| < h, the particle itself included, in no particular
// order, and is padded with dummy() up to a multiple of kPadding entries so that a loop can take
// its neighbours kPadding at a time without a remainder (PairRecords gives the dummy a record far
// from every particle).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace sph {

class NeighbourList {
 public:
  static constexpr std::uint32_t kPadding = 8;

  std::uint32_t fluid_count() const { return fluid_; }
  std::uint32_t ghost_count() const { return ghosts_; }
  std::uint32_t dummy() const { return fluid_ + ghosts_; }
  // The neighbours of fluid particle i (self included), without the padding.
  std::span<const std::uint32_t> of(std::uint32_t i) const { return {padded(i), count_[i]}; }
  // The same list with its padding: padded_count(i) is a multiple of kPadding, >= count.
  const std::uint32_t* padded(std::uint32_t i) const { return base_[thread_[i]] + offset_[i]; }
  std::uint32_t padded_count(std::uint32_t i) const {
    return (count_[i] + kPadding - 1) / kPadding * kPadding;
  }
  // Sum of the list lengths (self pairs included, padding not).
  std::size_t pair_count() const;
  // Whether the lists describe the particles as they are: set by finish(), cleared by invalidate()
  // (sort_by_cell, which moves the particles and remakes the ghosts).
  bool current() const { return current_; }
  void invalidate() { current_ = false; }

  // Building, in three steps: start(); from each OpenMP thread, append() each particle's list
  // to that thread's writer; then finish() (serial: it notes where each writer's storage is).
  // One cache line or more each, so that two threads' writers never share one.
  class alignas(64) Writer {
   public:
    // Particle i's list is the `count` indices at src; src must be readable up to count rounded
    // up to kPadding (what lies beyond count there is replaced by the padding).
    void append(std::uint32_t i, const std::uint32_t* src, std::uint32_t count) {
      const std::uint32_t padded = (count + kPadding - 1) / kPadding * kPadding;
      if (used_ + padded > capacity_) grow(used_ + padded);
      std::uint32_t* dst = storage_.get() + used_;
#if defined(__AVX2__)
      // Whole 8-entry blocks by vector moves, the last one blended with the padding: GCC turns
      // the plain loop into a call to memmove, which cost 7% of a 50k sub-step (perf, sph-bench).
      static_assert(kPadding == 8);
      const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
      const __m256i pad = _mm256_set1_epi32(int(dummy_));
      for (std::uint32_t q = 0; q < padded; q += kPadding) {
        const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + q));
        const __m256i beyond = _mm256_cmpgt_epi32(_mm256_add_epi32(lane, _mm256_set1_epi32(int(q))),
                                                  _mm256_set1_epi32(int(count) - 1));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + q),
                            _mm256_blendv_epi8(v, pad, beyond));
      }
#else
      for (std::uint32_t q = 0; q < padded; q += kPadding)
        for (std::uint32_t u = 0; u < kPadding; ++u) dst[q + u] = src[q + u];
      for (std::uint32_t q = count; q < padded; ++q) dst[q] = dummy_;
#endif
      offset_[i] = std::uint32_t(used_);
      count_[i] = count;
      thread_[i] = thread_index_;
      used_ += padded;
    }

   private:
    friend class NeighbourList;
    void grow(std::size_t need);
    std::unique_ptr<std::uint32_t[]> storage_;
    std::size_t capacity_ = 0, used_ = 0, share_hint_ = 0;
    std::uint32_t dummy_ = 0;
    std::uint8_t thread_index_ = 0;
    std::uint32_t* offset_ = nullptr;  // the list's per-particle arrays
    std::uint32_t* count_ = nullptr;
    std::uint8_t* thread_ = nullptr;
  };
  // threads: at most 255.
  void start(std::uint32_t fluid, std::uint32_t ghosts, int threads);
  Writer& writer(int thread) {
    return writers_[std::size_t(thread)];
  }
  void finish();

 private:
  std::uint32_t fluid_ = 0, ghosts_ = 0;
  bool current_ = false;
  std::vector<const std::uint32_t*> base_;  // per writer, its storage (set by finish())
  std::vector<std::uint32_t> count_;
  std::vector<std::uint32_t> offset_;  // per particle, into its writer's storage
  std::vector<std::uint8_t> thread_;   // per particle, the writer that holds it
  std::vector<Writer> writers_;
};

// What the force loop reads of a neighbour j, one 32-byte record per index of a NeighbourList
// (dummy() included: far away, all else zero), so that 8 neighbours are 8 aligned loads and one
// 8 x 8 transpose (force_stage.cpp) instead of 64 scattered ones.
struct alignas(32) PairRecord {
  float x, y, z;           // m
  float inv_density;       // 1/rho, m^3/kg
  float pressure_density;  // p/rho, m^2/s^2
  float vx, vy, vz;        // m/s
};

}  // namespace sph
