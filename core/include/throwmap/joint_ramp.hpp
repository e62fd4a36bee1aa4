// Synchronised joint-space velocity ramps for entering and leaving the velocity line
// (beyond the paper, whose step entry asks a velocity jump of every joint): all joints'
// command-to-command velocities change linearly over K periods, so each joint accelerates
// at the constant rate qd / (K T_r) along a straight joint-space segment.
//   entry: from rest at c_{-K} to the line's first segment velocity qd0 on the segment
//          that ends at c_0 = L_d(0)'s pose; segment j of K has velocity qd0 j / K, so
//          the speed along V_e never exceeds the line's before the line (the paper's
//          condition, checked again in task space by the planner);
//   stop:  from the line's last segment velocity qdN at c_N down to rest: segment j has
//          velocity qdN (K - j) / K (the last is 0: the final command repeats, at rest).
#pragma once

#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

// The K commands before c0 (c_{-K} .. c_{-1}), oldest first. K >= 1.
std::vector<VecX> entry_ramp(const VecX& c0, const VecX& qd0, int K, double T_r);
// The K commands after cN (c_{N+1} .. c_{N+K}). K >= 1.
std::vector<VecX> stop_ramp(const VecX& cN, const VecX& qdN, int K, double T_r);

}  // namespace throwmap
