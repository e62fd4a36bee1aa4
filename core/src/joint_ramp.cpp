#include "throwmap/joint_ramp.hpp"

#include "throwmap/error.hpp"

namespace throwmap {

std::vector<VecX> entry_ramp(const VecX& c0, const VecX& qd0, int K, double T_r) {
  if (K < 1 || !(T_r > 0)) throw InputError("ramp", "needs K >= 1 and T_r > 0");
  // c_{-K} = c0 - T_r qd0 (1 + ... + K) / K, then add segment j's motion T_r qd0 j / K.
  std::vector<VecX> out;
  VecX c = c0 - T_r * qd0 * (K + 1) / 2.0;
  for (int j = 1; j <= K; ++j) {
    out.push_back(c);
    c += T_r * qd0 * j / K;
  }
  return out;
}

std::vector<VecX> stop_ramp(const VecX& cN, const VecX& qdN, int K, double T_r) {
  if (K < 1 || !(T_r > 0)) throw InputError("ramp", "needs K >= 1 and T_r > 0");
  std::vector<VecX> out;
  VecX c = cN;
  for (int j = 1; j <= K; ++j) {
    c += T_r * qdN * (K - j) / K;
    out.push_back(c);
  }
  return out;
}

}  // namespace throwmap
