// Mixed-strategy Nash equilibrium of a 2×2 zero-sum game, eq. (11)–(13) of the paper.
// The row player (robot: avoid, explore) maximises r_ij; the column player (patrolman: patrol,
// track) minimises it. A pure saddle point is returned where one exists; otherwise the row
// player's indifference condition (eq. 12) gives
//   p_1 = (r_22 − r_21) / (r_11 − r_12 − r_21 + r_22),
// the column player's q_1 = (r_22 − r_12) / (same), value = (r_11 r_22 − r_12 r_21) / (same).
#ifndef MNDQ_COMMON_AGENT_MNE_H_
#define MNDQ_COMMON_AGENT_MNE_H_

#include <algorithm>

namespace mndq {

struct Payoff2x2 {
  double r[2][2];  // row player's payoff; the column player's is the negative
};

struct MixedEquilibrium {
  double p[2];   // row player's strategy
  double q[2];   // column player's strategy
  double value;  // row player's expected payoff
  bool pure;     // a pure saddle point
};

// Inline: the policy's caller reads p and pure only, and keeps the payoff in registers.
inline MixedEquilibrium SolveZeroSum2x2(const Payoff2x2& g) {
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

#endif  // MNDQ_COMMON_AGENT_MNE_H_
