// The 2×2 zero-sum game solver, eq. (11)–(13).
#include "common/agent/mne.h"

#include <algorithm>
#include <cmath>

#include "common/util/random.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

// p·r·q: the row player's expected payoff.
double Expected(const Payoff2x2& g, const double p[2], const double q[2]) {
  double v = 0;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) v += p[i] * g.r[i][j] * q[j];
  }
  return v;
}

// The row player's guaranteed payoff when it plays (p, 1 − p).
double Guaranteed(const Payoff2x2& g, double p) {
  return std::min(p * g.r[0][0] + (1 - p) * g.r[1][0], p * g.r[0][1] + (1 - p) * g.r[1][1]);
}

// max over p of Guaranteed(p), by brute force.
//
// Tolerance: Guaranteed is concave and Lipschitz with constant L = max_j |r_1j − r_2j| <= 20
// for entries in [−10, 10]. On a grid of spacing h the best grid point is within L·h/2 of the
// maximum: 1e-4 for the 100001-point grid on [0, 1], too coarse for 1e-6. By concavity the true
// maximiser lies within one grid step of the best grid point, so a second grid of 2001 points
// over [p* − h, p* + h] (spacing 1e-8) brings the error under L·1e-8/2 = 1e-7 < 1e-6.
double BruteForceMaximin(const Payoff2x2& g) {
  constexpr int kCoarse = 100000;  // 100001 points
  const double h = 1.0 / kCoarse;
  double best = -1e300, best_p = 0;
  for (int i = 0; i <= kCoarse; ++i) {
    const double p = i * h;
    const double v = Guaranteed(g, p);
    if (v > best) {
      best = v;
      best_p = p;
    }
  }
  const double lo = std::max(0.0, best_p - h), hi = std::min(1.0, best_p + h);
  constexpr int kFine = 2000;  // 2001 points
  for (int i = 0; i <= kFine; ++i) best = std::max(best, Guaranteed(g, lo + (hi - lo) * i / kFine));
  return best;
}

void ExpectDistribution(const double x[2]) {
  EXPECT_GE(x[0], 0);
  EXPECT_GE(x[1], 0);
  EXPECT_LE(x[0], 1);
  EXPECT_LE(x[1], 1);
  EXPECT_NEAR(x[0] + x[1], 1, 1e-12);
}

TEST(SolveZeroSum2x2Test, MatchingPennies) {
  const MixedEquilibrium e = SolveZeroSum2x2({{{1, -1}, {-1, 1}}});
  EXPECT_FALSE(e.pure);
  EXPECT_NEAR(e.p[0], 0.5, 1e-12);
  EXPECT_NEAR(e.p[1], 0.5, 1e-12);
  EXPECT_NEAR(e.q[0], 0.5, 1e-12);
  EXPECT_NEAR(e.q[1], 0.5, 1e-12);
  EXPECT_NEAR(e.value, 0, 1e-12);
}

TEST(SolveZeroSum2x2Test, MixedByHand) {
  // No saddle point. Denominator 4 − 1 − 2 + 3 = 4: p1 = (3 − 2)/4, q1 = (3 − 1)/4,
  // value = (4·3 − 1·2)/4.
  const MixedEquilibrium e = SolveZeroSum2x2({{{4, 1}, {2, 3}}});
  EXPECT_FALSE(e.pure);
  EXPECT_NEAR(e.p[0], 0.25, 1e-12);
  EXPECT_NEAR(e.p[1], 0.75, 1e-12);
  EXPECT_NEAR(e.q[0], 0.5, 1e-12);
  EXPECT_NEAR(e.q[1], 0.5, 1e-12);
  EXPECT_NEAR(e.value, 2.5, 1e-12);
}

struct SaddleCase {
  Payoff2x2 game;
  int row, col;
  double value;
};

TEST(SolveZeroSum2x2Test, SaddlePointsArePure) {
  const SaddleCase cases[] = {
      {{{{3, 5}, {1, 4}}}, 0, 0, 3},  // row 1 dominates; column 1 is smaller
      {{{{1, 2}, {4, 3}}}, 1, 1, 3},
      {{{{2, -1}, {3, 0}}}, 1, 1, 0},  // row 2 dominates
      {{{{-5, 7}, {-6, 8}}}, 0, 0, -5},
      {{{{2, 5}, {3, 4}}}, 1, 0, 3},  // no row dominates; column 1 does (for the minimiser)
      {{{{1, 1}, {0, 2}}}, 0, 0, 1},  // a tie in the row
  };
  for (const SaddleCase& c : cases) {
    SCOPED_TRACE(testing::Message() << "game [[" << c.game.r[0][0] << "," << c.game.r[0][1] << "],["
                                    << c.game.r[1][0] << "," << c.game.r[1][1] << "]]");
    const MixedEquilibrium e = SolveZeroSum2x2(c.game);
    EXPECT_TRUE(e.pure);
    EXPECT_EQ(e.value, c.value);
    EXPECT_EQ(e.p[c.row], 1);
    EXPECT_EQ(e.p[1 - c.row], 0);
    EXPECT_EQ(e.q[c.col], 1);
    EXPECT_EQ(e.q[1 - c.col], 0);
  }
}

TEST(SolveZeroSum2x2Test, AllEqualIsPure) {
  const MixedEquilibrium e = SolveZeroSum2x2({{{2.5, 2.5}, {2.5, 2.5}}});
  EXPECT_TRUE(e.pure);
  EXPECT_EQ(e.value, 2.5);
  ExpectDistribution(e.p);
  ExpectDistribution(e.q);
  EXPECT_EQ(e.p[0] + e.p[1], 1);
  EXPECT_EQ(e.q[0] + e.q[1], 1);
}

TEST(SolveZeroSum2x2Test, AllZero) {
  const MixedEquilibrium e = SolveZeroSum2x2({{{0, 0}, {0, 0}}});
  EXPECT_TRUE(e.pure);
  EXPECT_EQ(e.value, 0);
  ExpectDistribution(e.p);
  ExpectDistribution(e.q);
}

TEST(SolveZeroSum2x2Test, RandomGamesMatchBruteForceAndAreEquilibria) {
  Rng rng(20240611, 0, Stream::kPlanning);
  int pure = 0, mixed = 0;
  for (int n = 0; n < 10000; ++n) {
    Payoff2x2 g;
    for (auto& row : g.r) {
      for (double& x : row) x = -10 + 20 * rng.Uniform();
    }
    const MixedEquilibrium e = SolveZeroSum2x2(g);
    SCOPED_TRACE(testing::Message() << "game " << n << " [[" << g.r[0][0] << "," << g.r[0][1]
                                    << "],[" << g.r[1][0] << "," << g.r[1][1] << "]]");
    (e.pure ? pure : mixed)++;
    ASSERT_NEAR(e.p[0] + e.p[1], 1, 1e-12);
    ASSERT_NEAR(e.q[0] + e.q[1], 1, 1e-12);
    for (int i = 0; i < 2; ++i) {
      ASSERT_GE(e.p[i], 0);
      ASSERT_GE(e.q[i], 0);
    }
    ASSERT_NEAR(e.value, BruteForceMaximin(g), 1e-6);
    ASSERT_NEAR(e.value, Expected(g, e.p, e.q), 1e-9);
    // Neither player gains by deviating to a pure strategy.
    const double v = Expected(g, e.p, e.q);
    const double pure_strategy[2][2] = {{1, 0}, {0, 1}};
    for (int i = 0; i < 2; ++i) {
      ASSERT_GE(v, Expected(g, pure_strategy[i], e.q) - 1e-9) << "row deviates to " << i;
      ASSERT_LE(v, Expected(g, e.p, pure_strategy[i]) + 1e-9) << "column deviates to " << i;
    }
    if (e.pure) {
      // A pure answer is a saddle point: its value is an entry of the matrix.
      const int i = e.p[0] == 1 ? 0 : 1, j = e.q[0] == 1 ? 0 : 1;
      ASSERT_EQ(e.p[i], 1);
      ASSERT_EQ(e.q[j], 1);
      ASSERT_EQ(e.value, g.r[i][j]);
    }
  }
  // Uniform random 2×2 games have a saddle point with probability 2/3.
  EXPECT_GT(pure, 6000);
  EXPECT_GT(mixed, 2800);
}

}  // namespace
}  // namespace mndq
