#include "common/agent/risk_state.h"

#include <cmath>
#include <cstdlib>
#include <numbers>

namespace mndq {

double Orientation(int dx, int dy) {
  constexpr double kPi = std::numbers::pi;
  const double slope = dx != 0 ? std::atan(static_cast<double>(dy) / dx) : 0.0;
  if (dy == 0 && dx >= 0) return 0;
  if (dy > 0 && dx > 0) return slope;
  if (dy > 0 && dx == 0) return kPi / 2;
  if (dy > 0 && dx < 0) return kPi + slope;
  if (dy == 0 && dx < 0) return kPi;
  if (dy < 0 && dx < 0) return kPi + slope;
  if (dy < 0 && dx == 0) return 3 * kPi / 2;
  return 2 * kPi + slope;  // dy < 0, dx > 0
}

int ThetaBin(double theta, int bins) {
  const double width = 2 * std::numbers::pi / bins;
  return static_cast<int>(std::floor((theta + width / 2) / width)) % bins;
}

RiskStates::RiskStates(int sensing_range, int theta_bins)
    : d_max_(sensing_range), bins_(theta_bins) {
  const int side = 2 * d_max_ + 1;
  bin_of_offset_.assign(side * side, 0);
  for (int dy = -d_max_; dy <= d_max_; ++dy) {
    for (int dx = -d_max_; dx <= d_max_; ++dx) {
      bin_of_offset_[(dy + d_max_) * side + dx + d_max_] = ThetaBin(Orientation(dx, dy), bins_);
    }
  }
  representative_.assign(count(), Offset{});
  for (int state = 1; state < count(); ++state) {
    const int d = Distance(state);
    const double centre = Bin(state) * 2 * std::numbers::pi / bins_;
    double best = 1e9;
    for (int dx = -d; dx <= d; ++dx) {
      for (int sign : {1, -1}) {
        const int dy = sign * (d - std::abs(dx));
        double gap = std::fabs(Orientation(dx, dy) - centre);
        gap = std::fmin(gap, 2 * std::numbers::pi - gap);
        if (gap < best - 1e-12) {
          best = gap;
          representative_[state] = {dx, dy};
        }
      }
    }
  }
}

}  // namespace mndq
