// The over-torque shutdown rule (see overtorque_monitor.hpp).
#include "throwmap/overtorque_monitor.hpp"

#include <cmath>
#include <limits>

#include "throwmap/error.hpp"

namespace throwmap {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Sample times are sums of float-exact steps; a window equal to a whole number of steps
// must compare as equal, not one step late.
constexpr double kTimeTol = 1e-9;  // [s]
}  // namespace

OvertorqueMonitor::OvertorqueMonitor(const VecX& threshold, double window_s, std::vector<std::string> names)
    : threshold_(threshold), window_(window_s), names_(std::move(names)) {
  if (!(window_s >= 0.0) || !std::isfinite(window_s)) throw InputError("shutdown_window_s", "must be >= 0");
  for (Eigen::Index i = 0; i < threshold.size(); ++i)
    if (threshold[i] < 0.0) throw InputError("shutdown_torque", "must be >= 0 (0 = no rule)");
  const auto n = static_cast<std::size_t>(threshold.size());
  names_.resize(n);
  since_.assign(n, kNaN);
  off_.assign(n, 0);
}

bool OvertorqueMonitor::update(int i, double t, double demand) {
  const auto k = static_cast<std::size_t>(i);
  if (off_[k]) return true;
  const double thr = threshold_[i];
  if (!(thr > 0.0) || !std::isfinite(thr)) return false;
  if (!(std::abs(demand) > thr)) {  // NaN demand counts as below: the run stops on it anyway
    since_[k] = kNaN;
    return false;
  }
  if (std::isnan(since_[k])) {
    since_[k] = t;
    return false;
  }
  if (t - since_[k] < window_ - kTimeTol) return false;
  off_[k] = 1;
  shutdowns_.push_back(Shutdown{names_[k], i, t, demand, thr});
  return true;
}

}  // namespace throwmap
