// Seeded random streams. Every generator in the project is xoshiro256** (Blackman and Vigna,
// 2018; public-domain reference algorithm, a few lines) with its 256-bit state filled by
// std::seed_seq from (seed, owner, stream): explicitly seeded, the same sequence on every
// platform, and several times faster than std::mt19937_64, which the planner's profile showed
// at 14% of the learner's time. The helpers below turn its output into numbers without std::
// distributions, whose algorithms differ between standard libraries.
#ifndef MNDQ_COMMON_UTIL_RANDOM_H_
#define MNDQ_COMMON_UTIL_RANDOM_H_

#include <array>
#include <cstdint>
#include <random>

namespace mndq {

// Which consumer a stream belongs to (DESIGN.md §8: streams are split by identity).
enum class Stream : uint32_t {
  kEnvironment = 1,
  kPolicy = 2,
  kPlanning = 3,
  kEvaluationEnvironment = 4,
  kEvaluationPolicy = 5,
  kNetworkInit = 6,  // the DDPG networks' initial weights
};

class Rng {
 public:
  // Seeded from (seed, owner, stream): owner is an actor id, or kLearnerOwner for the learner.
  static constexpr uint32_t kLearnerOwner = 0xFFFFFFFFu;
  Rng(uint64_t seed, uint32_t owner, Stream stream) {
    std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), owner,
                      static_cast<uint32_t>(stream)};
    uint32_t words[8];
    seq.generate(words, words + 8);
    for (int i = 0; i < 4; ++i) s_[i] = (uint64_t{words[2 * i]} << 32) | words[2 * i + 1];
    if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;  // the one state xoshiro must avoid
  }

  // The whole state, for checkpoints: SetState(GetState()) continues the same sequence.
  std::array<uint64_t, 4> GetState() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  void SetState(const std::array<uint64_t, 4>& s) {
    for (int i = 0; i < 4; ++i) s_[i] = s[i];
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, n), n > 0 (Lemire's multiply-shift; the bias is < n / 2^64, negligible here).
  uint32_t UniformInt(uint32_t n) {
    return static_cast<uint32_t>((static_cast<unsigned __int128>(Next()) * n) >> 64);
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace mndq

#endif  // MNDQ_COMMON_UTIL_RANDOM_H_
