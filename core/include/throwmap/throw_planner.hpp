// The throw planner (paper sections II-C to II-E): the release velocity V_e, a line
// L_d(n) = n T_r V_d + L_d(0) (eq 7) placed in the sparse reachable map (eq 9),
// point-by-point IK along it from the SRM joints of L_d(0) (eqs 14-17), a setup phase
// by the TMP from the initial pose, the velocity phase, and a stop phase. Every command
// is checked against the joint limits and for self-collision; the result carries a
// per-joint feasibility report (peak velocity, acceleration and inverse-dynamics
// torque with the ball in the hand, against the actuator limits).
//
// Frames: W = the model's root frame (the Hubo Torso: +x forward, +z up); the SRM
// stores points in its chain base frame B (converted once with X_WB at the SRM's
// static joint values).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "throwmap/actuator_limits.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/inverse_kinematics.hpp"
#include "throwmap/release_velocity.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/srm_index.hpp"
#include "throwmap/throw_style.hpp"

namespace throwmap {

// Throw styles are defined by motion, for any robot (throw_style.hpp): the hand's path
// relative to the shoulder and the torso axes. Each style also presets the pitch when
// the request gives none.

enum class EntryMode {
  kStep,    // the paper: TMP to rest at L_d(0), then the line: a step in joint velocity
  kMoving,  // TMP with a final velocity: reach L_d(0) already moving at the line's joint
            // velocity (q(1) - q(0)) / T_r on the same step for all joints
};
const char* to_string(EntryMode mode);
EntryMode entry_mode_from_string(const std::string& s);  // "step" | "moving"

enum class PlanMethod {
  kPaper,       // the published method: first valid line, step entry, release at the last
                // point, no retargeting, the TMP under the software caps profile
  kExecutable,  // beyond the paper: search within a time budget for the line, release point,
                // pitch and arm redundancy with the lowest peak/limit ratio on the physical
                // actuator model; moving entry and a torque-limited stop; lines the greedy
                // solve cannot hold are optimised whole with their entry and stop
                // (line_optimizer.hpp) in a second round (the default)
};
const char* to_string(PlanMethod method);
PlanMethod plan_method_from_string(const std::string& s);  // "paper" | "executable"

// The share of every no-load speed the executable method's line may use; the rest is
// left to the position servo to correct its lag (executable_planner.cpp). `throwmap srm
// reach --speed-share` bounds lines at the same share.
inline constexpr double kExecutableLineSpeedShare = 0.85;

struct ThrowRequest {
  PlanMethod method = PlanMethod::kExecutable;
  // Executable method: wall-clock search budget [ms]; 0 = no clock, the search ends by
  // max_candidates or `solutions` executable lines only (then the result is a pure
  // function of the request and seed; with a clock it depends on the machine's speed
  // only through where the search stops, recorded in ThrowPlan::stopped_by).
  double budget_ms = 100.0;
  // Executable method: the launch pitch may vary within [lo, hi] [rad] (0 <= lo <= hi < pi/2);
  // empty = the pitch alone.
  std::optional<std::array<double, 2>> pitch_band;
  // Executable method: release indices the search may use, [lo, hi] within 0..t_e/T_r;
  // empty = [ceil(N/2), N - 1] (N = t_e/T_r; [N, N] when N = 1). release_index >= 0 fixes it.
  std::optional<std::array<int, 2>> release_window;
  Vec3 p_WT = Vec3(3.0, 0.0, -1.074453);  // target: 3 m ahead on the Hubo's floor
  std::optional<Vec3> p_WR;               // release point for V_e; default the SRM mean
  LaunchMode launch = LaunchMode::kPitch;
  std::optional<double> pitch;            // [rad]; default from the style
  double gravity = 9.81;
  double t_e = 0.1;      // velocity duration [s], a whole multiple of T_r
  double T_r = 0.01;     // command period [s]
  double d = 0.02;       // eq (9) distance to the nearest SRM sample [m]
  IkOptions ik;
  int max_candidates = 2000;  // L_d(0) draws before giving up
  // Executable method, when nothing is found and there is no clock: add the line's reach
  // bound over the whole map to `why` (line_reach_bound.hpp; a few tenths of a second
  // on a 100k map). Not a JSON field: sweeps turn it off (it would dominate their rows).
  bool explain_bound = true;
  // Candidate i draws L_d(0) uniformly from SampleRng(seed, i) among the SRM samples
  // whose nominal line satisfies the style's region.
  std::uint64_t seed = 1;
  // Valid lines to evaluate: 1 takes the first (the paper); more keeps the one with the
  // lowest limit_ratio (beyond the paper: random SRM poses near a singularity need
  // joint speeds far beyond the actuators).
  int solutions = 1;
  ThrowStyle style = ThrowStyle::kUnderhand;
  VecX q_initial;             // empty: the model's zero pose
  EntryMode entry = EntryMode::kStep;
  int release_index = -1;     // point of the line where the hand opens; -1: the last (paper)
                              // or searched within release_window (executable)
  // After placing L_d(0), recompute V_e from the line's actual release point and rebuild
  // the line (3 fixed-point passes), so the ball lands on the target rather than on
  // "target + (actual release - assumed release)". The paper does not (false).
  bool retarget = true;
  double ball_mass = 0.0427;  // [kg] at the chain point until release
  // Scale on the actuator velocity / acceleration limits the TMP phases (setup, stop)
  // may use. Above 1 deliberately plans beyond the actuators (the report flags it):
  // with the openHubo estimates (12-18 rad/s^2) no joint reaches the ~10-20 rad/s a
  // 4.9 m/s line needs within its range, so the moving entry needs a larger scale.
  double velocity_scale = 1.0;
  double acceleration_scale = 1.0;
};

enum class PlanStatus {
  kOk,                 // a trajectory was found (`feasible` says whether it is executable)
  kReleaseImpossible,  // V_e has no solution (see release.status)
  kNoCandidate,        // max_candidates draws, none passed (see failures)
};
const char* to_string(PlanStatus status);

// Why candidate lines were rejected.
enum class RejectReason {
  kStyleRegion,     // the retargeted line left the style's region
  kNotWithinD,      // some L_d(n) farther than d from every SRM sample (eq 9)
  kIkFailed,        // IK did not converge on some point
  kJointLimit,      // IK stopped at a joint limit without converging
  kCollision,       // a line pose in self-collision
  kSetupNotArrived, // the setup TMP did not arrive within its step cap
  kSetupJointLimit, // a setup command outside the joint limits (moving entry: riding back)
  kSetupCollision,  // a setup command in self-collision
  kStopJointLimit,  // a joint cannot stop before its position limit
  kStopCollision,   // the stop phase collides
  kCapability,      // the sample cannot move the hand at |V_e| along V_e within the speed limits
  kLineSpeed,       // the solved line needs a joint faster than its no-load speed
  kEntryTorque,     // no entry ramp within the torque limits
  kStopTorque,      // no stop within the torque limits
  kSetupTorque,     // the setup move exceeds the torque limits
  kLineTorque,      // holding the line needs more than a joint's peak torque
  kCount
};
const char* to_string(RejectReason reason);

enum class Phase : std::uint8_t { kSetup, kVelocity, kStop };
const char* to_string(Phase phase);

// Per joint, the commanded trajectory against the physical actuator model. The torque is
// the inverse dynamics with the ball plus the reflected rotor inertia, J_a qdd. The
// physical model bounds acceleration through torque, so max_acceleration (a physical
// acceleration limit) is usually unknown (0); the software caps profile's acceleration is
// reported apart, for the record (caps_acceleration), and never decides feasibility.
struct JointFeasibility {
  std::string name;
  int q_index = -1;
  double peak_velocity = 0.0;      // |dq/dt| of the commands [rad/s]
  double peak_acceleration = 0.0;  // |d2q/dt2| of the commands [rad/s^2]
  double peak_torque = 0.0;        // |inverse dynamics + J_a qdd| with the ball [N m]
  double rms_torque = 0.0;         // over the whole trajectory [N m] (vs continuous_torque)
  int peak_velocity_step = -1, peak_acceleration_step = -1, peak_torque_step = -1;
  double max_velocity = 0.0, max_acceleration = 0.0, max_torque = 0.0;  // limits, 0 unknown
  double continuous_torque = 0.0;  // for the record: a 1 s throw is far inside thermal limits
  double caps_acceleration = 0.0;  // the software caps profile's value, 0 unknown
  bool velocity_ok = true, acceleration_ok = true, torque_ok = true;     // true when unknown
  // peak / limit (0 when the limit is unknown); the plan's limit_ratio is their max.
  double velocity_ratio() const { return max_velocity > 0 ? peak_velocity / max_velocity : 0.0; }
  double acceleration_ratio() const { return max_acceleration > 0 ? peak_acceleration / max_acceleration : 0.0; }
  double torque_ratio() const { return max_torque > 0 ? peak_torque / max_torque : 0.0; }
  double ratio() const { return std::max({velocity_ratio(), acceleration_ratio(), torque_ratio()}); }
  bool ok() const { return velocity_ok && acceleration_ok && torque_ok; }
};

// The one definition of executable: every ratio <= 1 (+1e-9).
double limit_ratio(const std::vector<JointFeasibility>& report);
bool within_limits(const std::vector<JointFeasibility>& report);

struct ThrowPlan {
  PlanStatus status = PlanStatus::kNoCandidate;
  ThrowRequest request;           // the inputs, defaults filled in (pitch, p_WR, q_initial)
  std::uint64_t model_hash = 0;
  std::uint64_t srm_key = 0;      // SrmHeader::request_key() of the map used
  std::size_t srm_samples = 0;
  ReleaseVelocity release;        // V_e as planned (from the actual release point when retargeting)
  Vec3 p_WR_actual = Vec3::Zero();     // L_d(release_index)
  Vec3 p_W_landing = Vec3::Zero();     // where the ball lands at the target's height
  double landing_miss = 0.0;           // |landing - target| [m]
  std::vector<Vec3> line_W;            // L_d(0..N)
  std::vector<VecX> line_q;            // their poses
  std::vector<double> line_residual;   // IK residual per point [m]
  int candidate = -1;                  // index i of the winning draw
  std::uint32_t srm_sample = 0;        // SRM sample used as L_d(0)
  std::size_t style_pool = 0;          // SRM samples whose nominal line fits the style's region
  int candidates_tried = 0;
  std::array<int, static_cast<std::size_t>(RejectReason::kCount)> rejected{};
  int ik_iterations = 0;               // summed over the winning line
  int solutions_found = 0;             // valid lines evaluated
  // max over the chain's joints of the peak / limit ratios (velocity, torque, and
  // acceleration where the physical model has a limit): the selection score; feasible
  // is limit_ratio <= 1 (one definition: limit_ratio() / within_limits() above).
  double limit_ratio = 0.0;
  std::string stopped_by;               // executable search: "budget" | "candidates" | "solutions"
  // Why the plan is not executable, in plain words, with the capability bound where it
  // applies; empty when feasible.
  std::string why;
  // The velocity capability of the search (executable method): the largest hand speed
  // along V_e over the samples tried, and how many of them reached |V_e| (lines are
  // tried only from those reaching |V_e| / 0.85, the line's speed share).
  double capability_best = 0.0;
  int capability_tried = 0, capability_reached = 0;
  int lines_optimised = 0;  // tracked lines the whole-line optimiser took on and kept
                            // within the limits (line_optimizer.hpp)
  // The least ratio (over the limits' shares) the optimiser reached on any line it took
  // on, kept or not (0: none optimised): how far the search came where nothing passed.
  double best_line_ratio = 0.0;
  double setup_seconds = 0.0;  // setup + velocity phase duration [s]
  // Commanded trajectory at T_r: time, full q, phase. Row release_step is L_d(release_index).
  std::vector<double> t;
  std::vector<VecX> q;
  std::vector<Phase> phase;
  int line_start_step = -1;  // row of L_d(0)
  int release_step = -1;
  std::vector<JointFeasibility> feasibility;  // the chain's joints
  bool feasible = false;                      // every joint within every known limit
  double plan_seconds = 0.0;
  std::vector<std::string> joint_names;       // of the chain, in chain order
  std::vector<int> chain_q;                   // their q indices
  std::string grasp_link;                     // the chain's tip link: its point P holds the ball
  Vec3 p_TP = Vec3::Zero();                   // P in the tip link frame
};

// One planner per thread: holds scratch state. The model, world, map and index must
// outlive it. The map's model hash must equal the world's model (InputError).
class ThrowPlanner {
 public:
  ThrowPlanner(const CollisionWorld& world, const SparseReachableMap& map, const SrmIndex& index,
               ActuatorLimits limits);
  ~ThrowPlanner();
  ThrowPlanner(const ThrowPlanner&) = delete;
  ThrowPlanner& operator=(const ThrowPlanner&) = delete;

  // InputError for malformed requests (non-finite numbers, t_e not a multiple of T_r,
  // d <= 0, a release index off the line, an initial pose of the wrong size / outside
  // the limits / in collision, a non-chain joint of the initial pose that differs from
  // the map's static value, missing acceleration limits on the chain).
  ThrowPlan plan(const ThrowRequest& request);

  const Chain& chain() const;
  Vec3 srm_mean_W() const;  // mean SRM point in W
  const ActuatorLimits& limits() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The paper's experiment (section III) for the Hubo right arm: target 3 m ahead on the
// floor, release for V_e at the paper's SRM mean (x 0, y -0.2145 = the right shoulder's
// Fig. 2 slice, 0.8 m above the floor), pitch 45 deg, t_e 0.1 s, T_r 0.01 s, underhand,
// the paper's method (step entry, release at the last point, no retargeting).
ThrowRequest paper_preset_request();
// The same target, pitch, t_e and T_r with the executable method.
ThrowRequest paper_executable_preset_request();
// "paper" | "paper-executable"; InputError naming `field` otherwise.
ThrowRequest preset_request(const std::string& name, const std::string& field = "preset");
std::vector<std::string> preset_names();

// Re-derives the feasibility report of a trajectory (commands at T_r, the ball on the
// chain point up to release_step). Used by the planner; public for tests and tools.
// Velocities are backward differences, accelerations second differences, torques the
// inverse dynamics at (q_k, central difference, second difference) + J_a qdd; the
// trajectory starts and ends at rest (q_{-1} = q_0, q_M = q_{M-1}).
std::vector<JointFeasibility> trajectory_feasibility(const Model& model, const Chain& chain,
                                                     const std::vector<VecX>& q, double T_r, int release_step,
                                                     double ball_mass, double gravity, const ActuatorLimits& limits);

}  // namespace throwmap
