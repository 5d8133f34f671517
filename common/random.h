// Seeded random streams. Every generator in the project is an explicitly seeded
// std::mt19937_64 (its output sequence is fixed by the C++ standard); the helpers below turn
// its output into numbers without std:: distributions, whose algorithms differ between
// standard libraries, so a seed gives the same run everywhere.
#ifndef MNDQ_COMMON_RANDOM_H_
#define MNDQ_COMMON_RANDOM_H_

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
};

class Rng {
 public:
  // Seeded from (seed, owner, stream): owner is an actor id, or kLearnerOwner for the learner.
  static constexpr uint32_t kLearnerOwner = 0xFFFFFFFFu;
  Rng(uint64_t seed, uint32_t owner, Stream stream) {
    std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), owner,
                      static_cast<uint32_t>(stream)};
    engine_.seed(seq);
  }

  uint64_t Next() { return engine_(); }
  // Uniform in [0, n), n > 0 (Lemire's multiply-shift; the bias is < n / 2^64, negligible here).
  uint32_t UniformInt(uint32_t n) {
    return static_cast<uint32_t>((static_cast<unsigned __int128>(engine_()) * n) >> 64);
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_RANDOM_H_
