#include "common/agent/mne.h"

#include <algorithm>

namespace mndq {

MixedEquilibrium SolveZeroSum2x2(const Payoff2x2& g) {
  const double r11 = g.r[0][0], r12 = g.r[0][1], r21 = g.r[1][0], r22 = g.r[1][1];
  // A saddle point: smallest in its row, largest in its column.
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double v = g.r[i][j];
      if (v <= g.r[i][1 - j] && v >= g.r[1 - i][j]) {
        MixedEquilibrium e{.p = {0, 0}, .q = {0, 0}, .value = v, .pure = true};
        e.p[i] = 1;
        e.q[j] = 1;
        return e;
      }
    }
  }
  // No saddle point: then r11 − r12 and r22 − r21 have one sign and r11 − r21 and r22 − r12
  // have one sign, so the denominator is not zero.
  const double denom = r11 - r12 - r21 + r22;
  const double p1 = std::clamp((r22 - r21) / denom, 0.0, 1.0);
  const double q1 = std::clamp((r22 - r12) / denom, 0.0, 1.0);
  return {.p = {p1, 1 - p1},
          .q = {q1, 1 - q1},
          .value = (r11 * r22 - r12 * r21) / denom,
          .pure = false};
}

}  // namespace mndq
