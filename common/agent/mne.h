// Mixed-strategy Nash equilibrium of a 2×2 zero-sum game, eq. (11)–(13) of the paper.
// The row player (robot: avoid, explore) maximises r_ij; the column player (patrolman: patrol,
// track) minimises it. A pure saddle point is returned where one exists; otherwise the row
// player's indifference condition (eq. 12) gives
//   p_1 = (r_22 − r_21) / (r_11 − r_12 − r_21 + r_22),
// the column player's q_1 = (r_22 − r_12) / (same), value = (r_11 r_22 − r_12 r_21) / (same).
#ifndef MNDQ_COMMON_AGENT_MNE_H_
#define MNDQ_COMMON_AGENT_MNE_H_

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

MixedEquilibrium SolveZeroSum2x2(const Payoff2x2& game);

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_MNE_H_
