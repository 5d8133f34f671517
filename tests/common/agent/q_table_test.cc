#include "common/agent/q_table.h"

#include <cmath>
#include <limits>
#include <vector>

#include "gtest/gtest.h"

namespace mndq {
namespace {

// The plain scans QTable's MaxOf and ArgMaxOf replaced (commit 424e1ca): the same results and
// the same random draws are expected of them on every row.
double ScanMax(const double* row, int n) {
  double best = row[0];
  for (int a = 1; a < n; ++a) best = row[a] > best ? row[a] : best;
  return best;
}

int ScanArgMax(const double* row, int n, Rng& rng) {
  int best = 0, ties = 1;
  for (int a = 1; a < n; ++a) {
    if (row[a] > row[best]) {
      best = a;
      ties = 1;
    } else if (row[a] == row[best]) {
      ++ties;
    }
  }
  if (ties == 1) return best;
  int pick = static_cast<int>(rng.UniformInt(ties));
  for (int a = 0; a < n; ++a) {
    if (row[a] == row[best] && pick-- == 0) return a;
  }
  return best;
}

// Rows of few distinct values (so ties are common), with −0.0 beside 0.0.
std::vector<double> RandomRow(Rng& rng, int n) {
  static constexpr double kValues[] = {-1.5, -0.0, 0.0, 0.25, 2.0};
  std::vector<double> row(n);
  for (double& v : row) v = kValues[rng.UniformInt(5)];
  return row;
}

void ExpectSameAsScans(const std::vector<double>& row, uint64_t seed) {
  const int n = static_cast<int>(row.size());
  const double max = QTable::MaxOf(row.data(), n), scan_max = ScanMax(row.data(), n);
  if (std::isnan(scan_max)) {
    EXPECT_TRUE(std::isnan(max));
  } else {
    EXPECT_EQ(max, scan_max);
    EXPECT_EQ(std::signbit(max), std::signbit(scan_max)) << "which of 0.0 and -0.0";
  }
  Rng a(seed, 0, Stream::kPolicy), b(seed, 0, Stream::kPolicy);
  EXPECT_EQ(QTable::ArgMaxOf(row.data(), n, a), ScanArgMax(row.data(), n, b));
  EXPECT_EQ(QTable::ArgMaxOf<SharedAccess>(row.data(), n, a), ScanArgMax(row.data(), n, b));
  EXPECT_EQ(a.GetState(), b.GetState()) << "the same draws";
}

TEST(QTableTest, MaxAndArgMaxEqualThePlainScansOnRowsWithTies) {
  Rng rng(7, 0, Stream::kPolicy);
  for (int n : {1, 2, 4, 5, 8}) {
    for (int i = 0; i < 3000; ++i) {
      SCOPED_TRACE(testing::Message() << "n " << n << ", row " << i);
      ExpectSameAsScans(RandomRow(rng, n), i);
    }
  }
}

// Tables never hold a NaN (the wire and checkpoints refuse non-finite values), but a NaN in a
// row must still give an action of the row, never one past it.
TEST(QTableTest, ANaNInARowStillGivesAnActionOfTheRow) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Rng rng(3, 0, Stream::kPolicy);
  for (int at = 0; at < 5; ++at) {
    for (std::vector<double> row :
         {std::vector<double>{0, 0, 0, 1, 0}, std::vector<double>{3, 1, 2, 1, 0},
          std::vector<double>(5, 0)}) {
      row[at] = nan;
      const int a = QTable::ArgMaxOf(row.data(), 5, rng);
      EXPECT_GE(a, 0) << "NaN at " << at;
      EXPECT_LT(a, 5) << "NaN at " << at;
    }
  }
  const std::vector<double> all_nan(5, nan);
  EXPECT_EQ(QTable::ArgMaxOf(all_nan.data(), 5, rng), 0);
}

}  // namespace
}  // namespace mndq
