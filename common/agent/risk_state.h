// Risk state S_e = (θ, d), eq. (7)–(9) of the paper (DESIGN.md §2).
// d = |Δx| + |Δy| (eq. 7) and θ the orientation of the patrolman seen from the robot (eq. 8),
// with Δx = x_patrol − x_robot, Δy = y_patrol − y_robot in map coordinates (y is the row, so
// θ = π/2 points down the map). θ is binned into `theta_bins` sectors centred on 0, 2π/bins, …
// Encoding: 0 when the patrolman is not seen; else 1 + θ_bin·(d_max + 1) + d.
#ifndef MNDQ_COMMON_AGENT_RISK_STATE_H_
#define MNDQ_COMMON_AGENT_RISK_STATE_H_

#include <vector>

namespace mndq {

// Eq. (8), all eight branches; in [0, 2π).
double Orientation(int dx, int dy);
// Sector of θ: floor((θ + w/2) / w) mod bins with w = 2π / bins.
int ThetaBin(double theta, int bins);

struct Offset {
  int dx = 0;
  int dy = 0;
  friend bool operator==(const Offset&, const Offset&) = default;
};

class RiskStates {
 public:
  RiskStates(int sensing_range, int theta_bins);

  int count() const { return 1 + bins_ * (d_max_ + 1); }
  int sensing_range() const { return d_max_; }
  // The state of a patrolman seen at offset (dx, dy); 0 when it is beyond d_max.
  int Encode(int dx, int dy) const {
    const int d = (dx < 0 ? -dx : dx) + (dy < 0 ? -dy : dy);
    if (d > d_max_) return 0;
    return 1 + bin_of_offset_[(dy + d_max_) * (2 * d_max_ + 1) + dx + d_max_] * (d_max_ + 1) + d;
  }
  int Distance(int state) const { return state == 0 ? -1 : (state - 1) % (d_max_ + 1); }
  int Bin(int state) const { return state == 0 ? -1 : (state - 1) / (d_max_ + 1); }
  // An offset of that distance whose θ is nearest the sector's centre: what the planner
  // assumes when it has only the state (DESIGN.md §5). Precomputed.
  Offset Representative(int state) const { return representative_[state]; }

 private:
  int d_max_;
  int bins_;
  std::vector<int> bin_of_offset_;  // [(dy + d) * (2d + 1) + dx + d]
  std::vector<Offset> representative_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_RISK_STATE_H_
