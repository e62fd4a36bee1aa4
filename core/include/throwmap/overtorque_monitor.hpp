// The over-torque shutdown rule of a joint's motor controller (issue #12): a joint whose
// demanded torque stays above its shutdown threshold for longer than a time window is
// switched off (no motor torque from then on). The monitor is fed one sample per control
// step: the demand at time t, held until the next sample.
//
// Timing, exactly: an interval above starts at the first sample with |demand| > threshold
// (t_s); every later sample above adds to it, a sample at or below the threshold ends it
// (the timer restarts from zero). The joint is switched off at the first sample t above
// the threshold with t - t_s >= window, i.e. once the demand has been held above the
// threshold for the whole window and is still above it: a burst held for exactly the
// window is tolerated, one more sample trips the rule. Threshold 0 = no rule for that
// joint; window 0 trips on the second consecutive sample above.
#pragma once

#include <string>
#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

struct Shutdown {
  std::string joint;
  int q_index = -1;
  double t = 0.0;       // when the joint was switched off [s]
  double demand = 0.0;  // the signed demand that tripped it [N m]
  double threshold = 0.0;
};

class OvertorqueMonitor {
 public:
  OvertorqueMonitor() = default;
  // threshold per joint [N m] (0 or non-finite: no rule), window [s] (>= 0). InputError
  // for a negative threshold or window.
  OvertorqueMonitor(const VecX& threshold, double window_s, std::vector<std::string> names = {});

  // The demand of joint i at time t (samples in increasing t per joint). Returns true
  // when the joint is off after this sample (it tripped now or earlier).
  bool update(int i, double t, double demand);
  bool off(int i) const { return off_[static_cast<std::size_t>(i)] != 0; }
  bool any_off() const { return !shutdowns_.empty(); }
  // In the order they happened.
  const std::vector<Shutdown>& shutdowns() const { return shutdowns_; }
  int size() const { return static_cast<int>(threshold_.size()); }

 private:
  VecX threshold_;
  double window_ = 0.0;
  std::vector<std::string> names_;
  std::vector<double> since_;  // t_s of the open interval; NaN when below
  std::vector<char> off_;
  std::vector<Shutdown> shutdowns_;
};

}  // namespace throwmap
