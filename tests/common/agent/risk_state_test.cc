// Risk state S_e = (θ, d), eq. (7)–(9) (DESIGN.md §2).
#include "common/agent/risk_state.h"

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr double kPi = std::numbers::pi;

double Degrees(double deg) { return deg * kPi / 180; }

TEST(OrientationTest, AllEightBranches) {
  constexpr double kTol = 1e-12;
  EXPECT_NEAR(Orientation(3, 0), 0, kTol);              // dy = 0, dx > 0
  EXPECT_NEAR(Orientation(1, 1), kPi / 4, kTol);        // dy > 0, dx > 0
  EXPECT_NEAR(Orientation(0, 2), kPi / 2, kTol);        // dy > 0, dx = 0
  EXPECT_NEAR(Orientation(-1, 1), 3 * kPi / 4, kTol);   // dy > 0, dx < 0
  EXPECT_NEAR(Orientation(-2, 0), kPi, kTol);           // dy = 0, dx < 0
  EXPECT_NEAR(Orientation(-1, -1), 5 * kPi / 4, kTol);  // dy < 0, dx < 0
  EXPECT_NEAR(Orientation(0, -3), 3 * kPi / 2, kTol);   // dy < 0, dx = 0
  EXPECT_NEAR(Orientation(1, -1), 7 * kPi / 4, kTol);   // dy < 0, dx > 0
  // Off the diagonals too.
  EXPECT_NEAR(Orientation(2, 1), std::atan(0.5), kTol);
  EXPECT_NEAR(Orientation(-1, 2), kPi - std::atan(2.0), kTol);
  EXPECT_NEAR(Orientation(-3, -1), kPi + std::atan(1.0 / 3), kTol);
  EXPECT_NEAR(Orientation(1, -2), 2 * kPi - std::atan(2.0), kTol);
  EXPECT_EQ(Orientation(0, 0), 0);
}

TEST(OrientationTest, AgreesWithAtan2AndStaysInRange) {
  for (int dy = -7; dy <= 7; ++dy) {
    for (int dx = -7; dx <= 7; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const double theta = Orientation(dx, dy);
      ASSERT_GE(theta, 0) << dx << "," << dy;
      ASSERT_LT(theta, 2 * kPi) << dx << "," << dy;
      double want = std::atan2(dy, dx);
      if (want < 0) want += 2 * kPi;
      ASSERT_NEAR(theta, want, 1e-12) << dx << "," << dy;
    }
  }
}

TEST(ThetaBinTest, SectorsAreCentredOnTheCompassDirections) {
  EXPECT_EQ(ThetaBin(0, 8), 0);
  EXPECT_EQ(ThetaBin(Degrees(22.4), 8), 0);
  EXPECT_EQ(ThetaBin(Degrees(22.6), 8), 1);
  EXPECT_EQ(ThetaBin(Degrees(45), 8), 1);
  EXPECT_EQ(ThetaBin(Degrees(67.4), 8), 1);
  EXPECT_EQ(ThetaBin(Degrees(67.6), 8), 2);
  EXPECT_EQ(ThetaBin(Degrees(90), 8), 2);
  EXPECT_EQ(ThetaBin(Degrees(180), 8), 4);
  EXPECT_EQ(ThetaBin(Degrees(270), 8), 6);
  EXPECT_EQ(ThetaBin(Degrees(315), 8), 7);
  EXPECT_EQ(ThetaBin(Degrees(337.4), 8), 7);
  EXPECT_EQ(ThetaBin(Degrees(337.6), 8), 0) << "wraps back to the east sector";
  EXPECT_EQ(ThetaBin(Degrees(359), 8), 0);
  // Four bins: 90° sectors centred on E, S, W, N.
  EXPECT_EQ(ThetaBin(Degrees(44), 4), 0);
  EXPECT_EQ(ThetaBin(Degrees(46), 4), 1);
  EXPECT_EQ(ThetaBin(Degrees(314), 4), 3);
  EXPECT_EQ(ThetaBin(Degrees(316), 4), 0);
  // One bin holds everything.
  EXPECT_EQ(ThetaBin(Degrees(200), 1), 0);
}

TEST(ThetaBinTest, EveryAngleLandsInItsNearestCentre) {
  for (int bins : {1, 2, 3, 4, 6, 8, 12, 16}) {
    const double w = 2 * kPi / bins;
    for (int k = 0; k < 3600; ++k) {
      const double theta = Degrees(k * 0.1 + 0.05);  // never exactly on a boundary
      const int bin = ThetaBin(theta, bins);
      ASSERT_GE(bin, 0);
      ASSERT_LT(bin, bins);
      double gap = std::fabs(theta - bin * w);
      gap = std::fmin(gap, 2 * kPi - gap);
      ASSERT_LE(gap, w / 2 + 1e-12) << "bins " << bins << " theta " << theta;
    }
  }
}

TEST(RiskStatesTest, CountAndRange) {
  const RiskStates rs(5, 8);
  EXPECT_EQ(rs.sensing_range(), 5);
  EXPECT_EQ(rs.count(), 1 + 8 * 6);
  EXPECT_EQ(RiskStates(3, 4).count(), 1 + 4 * 4);
  EXPECT_EQ(RiskStates(0, 8).count(), 9);
}

TEST(RiskStatesTest, ZeroBeyondTheSensingRange) {
  const RiskStates rs(3, 8);
  EXPECT_EQ(rs.Encode(4, 0), 0);
  EXPECT_EQ(rs.Encode(2, 2), 0);
  EXPECT_EQ(rs.Encode(-1, -3), 0);
  EXPECT_EQ(rs.Encode(0, 10), 0);
  EXPECT_NE(rs.Encode(3, 0), 0) << "on the range is seen";
  EXPECT_NE(rs.Encode(-1, 2), 0);
  EXPECT_EQ(rs.Distance(0), -1);
  EXPECT_EQ(rs.Bin(0), -1);
}

TEST(RiskStatesTest, EncodingFormula) {
  const int d_max = 5;
  const RiskStates rs(d_max, 8);
  EXPECT_EQ(rs.Encode(0, 0), 1);              // bin 0, d 0
  EXPECT_EQ(rs.Encode(3, 0), 1 + 0 * 6 + 3);  // east
  EXPECT_EQ(rs.Encode(2, 2), 1 + 1 * 6 + 4);  // south-east (y grows down)
  EXPECT_EQ(rs.Encode(0, 1), 1 + 2 * 6 + 1);  // south
  EXPECT_EQ(rs.Encode(-1, 1), 1 + 3 * 6 + 2);
  EXPECT_EQ(rs.Encode(-5, 0), 1 + 4 * 6 + 5);  // west
  EXPECT_EQ(rs.Encode(-2, -2), 1 + 5 * 6 + 4);
  EXPECT_EQ(rs.Encode(0, -4), 1 + 6 * 6 + 4);  // north
  EXPECT_EQ(rs.Encode(1, -1), 1 + 7 * 6 + 2);
  EXPECT_EQ(rs.Encode(4, -1), 1 + 0 * 6 + 5) << "14° is in the east sector";
  for (int dy = -d_max; dy <= d_max; ++dy) {
    for (int dx = -d_max; dx <= d_max; ++dx) {
      const int d = std::abs(dx) + std::abs(dy);
      const int want = d > d_max ? 0 : 1 + ThetaBin(Orientation(dx, dy), 8) * (d_max + 1) + d;
      ASSERT_EQ(rs.Encode(dx, dy), want) << dx << "," << dy;
    }
  }
}

class RiskStatesParamTest : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(RiskStatesParamTest, DistanceAndBinInvertEncode) {
  const auto [d_max, bins] = GetParam();
  const RiskStates rs(d_max, bins);
  std::set<int> seen;
  for (int dy = -d_max; dy <= d_max; ++dy) {
    for (int dx = -d_max; dx <= d_max; ++dx) {
      const int d = std::abs(dx) + std::abs(dy);
      if (d > d_max) continue;
      const int s = rs.Encode(dx, dy);
      ASSERT_GE(s, 1);
      ASSERT_LT(s, rs.count());
      ASSERT_EQ(rs.Distance(s), d) << dx << "," << dy;
      ASSERT_EQ(rs.Bin(s), ThetaBin(Orientation(dx, dy), bins)) << dx << "," << dy;
      seen.insert(s);
    }
  }
  // And the other way round: every state's (bin, d) encodes back to itself.
  for (int s = 1; s < rs.count(); ++s) {
    ASSERT_EQ(1 + rs.Bin(s) * (d_max + 1) + rs.Distance(s), s);
    ASSERT_LT(rs.Bin(s), bins);
    ASSERT_LE(rs.Distance(s), d_max);
  }
  EXPECT_FALSE(seen.empty());
}

TEST_P(RiskStatesParamTest, RepresentativeHasTheStatesDistanceAndBin) {
  const auto [d_max, bins] = GetParam();
  const RiskStates rs(d_max, bins);
  // Which states some offset reaches.
  std::set<int> reachable;
  for (int dy = -d_max; dy <= d_max; ++dy) {
    for (int dx = -d_max; dx <= d_max; ++dx) {
      if (std::abs(dx) + std::abs(dy) <= d_max) reachable.insert(rs.Encode(dx, dy));
    }
  }
  int checked = 0;
  for (int s = 1; s < rs.count(); ++s) {
    const Offset o = rs.Representative(s);
    ASSERT_EQ(std::abs(o.dx) + std::abs(o.dy), rs.Distance(s)) << "state " << s;
    if (reachable.count(s)) {
      ASSERT_EQ(rs.Encode(o.dx, o.dy), s)
          << "state " << s << " (bin " << rs.Bin(s) << ", d " << rs.Distance(s)
          << ") representative (" << o.dx << "," << o.dy << ")";
      ++checked;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(reachable.size()));
}

INSTANTIATE_TEST_SUITE_P(Ranges, RiskStatesParamTest,
                         ::testing::Values(std::pair{5, 8}, std::pair{3, 8}, std::pair{1, 8},
                                           std::pair{0, 8}, std::pair{7, 8}, std::pair{5, 4},
                                           std::pair{5, 1}, std::pair{5, 2}, std::pair{6, 3},
                                           std::pair{6, 6}, std::pair{8, 12}, std::pair{10, 16}),
                         [](const ::testing::TestParamInfo<std::pair<int, int>>& info) {
                           return absl::StrCat("d", info.param.first, "_bins", info.param.second);
                         });

TEST(RiskStatesTest, RepresentativeOfCompassStatesIsOnTheAxis) {
  const RiskStates rs(5, 8);
  EXPECT_EQ(rs.Representative(rs.Encode(3, 0)), (Offset{3, 0}));
  EXPECT_EQ(rs.Representative(rs.Encode(0, 4)), (Offset{0, 4}));
  EXPECT_EQ(rs.Representative(rs.Encode(-2, 0)), (Offset{-2, 0}));
  EXPECT_EQ(rs.Representative(rs.Encode(0, -5)), (Offset{0, -5}));
  EXPECT_EQ(rs.Representative(rs.Encode(2, 2)), (Offset{2, 2}));
  EXPECT_EQ(rs.Representative(rs.Encode(-1, -1)), (Offset{-1, -1}));
}

}  // namespace
}  // namespace mndq
