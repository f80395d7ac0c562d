// hrc inside a callback with the shape of libfranka's torque control callback
// (franka::Robot::control(std::function<franka::Torques(const franka::RobotState&,
// franka::Duration)>)): state in, torques out, a motion-finished flag. The RobotState, Torques and
// Duration below are stand-ins with the fields used (libfranka is not linked); with libfranka, the
// lambda is passed to robot.control() unchanged, with q, dq and O_F_ext_hat_K of the real state.
//
// libfranka's conventions, which the controller is told about before the loop (docs/SENSORS.md):
// - O_F_ext_hat_K is the "estimated external wrench (force, torque) acting on stiffness frame,
//   expressed relative to the base frame" (libfranka include/franka/robot_state.h): base frame "O",
//   so frame = base. Its sign is that of the reaction, the negative of the force the human applies
//   (https://github.com/frankaemika/libfranka/issues/26,
//   https://github.com/frankaemika/franka_ros/issues/254): sign = reaction.
// - franka::Torques "stores joint-level torque commands without gravity and friction"
//   (https://github.com/frankaemika/libfranka/blob/master/include/franka/control_types.h): the
//   robot adds gravity itself, so the controller's output must exclude G(q):
//   [controller] robot_compensates_gravity = true.
//
//   franka_style [scenario.toml]
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "hrc.h"
#include "plant.hpp"

namespace stand_in {

struct RobotState {              // franka::RobotState (the fields used; 2 joints here, 7 on a Panda)
  std::array<double, 2> q{};     // measured joint positions, rad
  std::array<double, 2> dq{};    // measured joint velocities, rad/s
  // Estimated external wrench, base frame, reaction sign (the negative of what the human applies).
  std::array<double, 6> O_F_ext_hat_K{};
};

struct Duration {  // franka::Duration: time since the previous callback
  double s = 0.0;
  double toSec() const { return s; }
};

struct Torques {  // franka::Torques: joint torques without gravity (the robot adds G(q))
  std::array<double, 2> tau_J{};
  bool motion_finished = false;
};

using Callback = std::function<Torques(const RobotState&, Duration)>;

// franka::Robot::control stand-in: calls the callback every millisecond with the plant's state and
// applies the torques plus the robot's own gravity compensation, until the callback reports
// motion_finished. Like libfranka, it reports the external wrench with the reaction sign.
inline size_t control(example::Plant& plant, const Callback& cb) {
  RobotState state;
  Duration period{0.0};  // libfranka passes 0 on the first call
  double t = 0.0;
  size_t calls = 0;
  for (;;) {
    state.q = plant.q;
    state.dq = plant.qd;
    for (size_t i = 0; i < 6; ++i) state.O_F_ext_hat_K[i] = -plant.wrench[i];
    const Torques tau = cb(state, period);
    ++calls;
    if (tau.motion_finished) return calls;
    std::array<double, 2> g{};  // the robot's gravity compensation, added to the command
    example::check(hrc_robot_gravity(plant.robot, plant.q.data(), g.data(), 2), "hrc_robot_gravity");
    plant.step(t, 1e-3, {tau.tau_J[0] + g[0], tau.tau_J[1] + g[1]});
    t += 1e-3;
    period.s = 1e-3;
  }
}

}  // namespace stand_in

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "scenarios/handover_change.toml";
  HrcOnlineInfo info{};
  HrcOnline* ctl = example::open_controller(path, info);
  // libfranka's conventions (see the top of this file), set before the first tick.
  HrcSensorSettings sensor{};
  sensor.struct_size = sizeof(HrcSensorSettings);
  example::check(hrc_online_sensor(ctl, &sensor), "hrc_online_sensor");  // the scenario's, e.g. its filter
  sensor.frame = HRC_WRENCH_FRAME_BASE;
  sensor.sign = HRC_WRENCH_SIGN_REACTION;
  example::check(hrc_online_set_sensor(ctl, &sensor), "hrc_online_set_sensor");
  example::check(hrc_online_set_robot_compensates_gravity(ctl, true),
                 "hrc_online_set_robot_compensates_gravity");

  example::Plant plant(example::inverse_kinematics(0.5, 0.8));
  double time = info.t0;
  double peak = 0.0;
  bool failed = false;
  // The control law: one hrc_online_step per callback. No allocation, no lock, no exception.
  auto callback = [&](const stand_in::RobotState& s, stand_in::Duration period) -> stand_in::Torques {
    time += period.toSec();
    stand_in::Torques out;
    const HrcStatus st = hrc_online_step(ctl, time, s.q.data(), s.dq.data(), s.O_F_ext_hat_K.data(),
                                         s.O_F_ext_hat_K.size(), out.tau_J.data(), out.tau_J.size());
    if (st < 0) {  // stop: libfranka would get zero torque and motion_finished
      failed = true;
      out.tau_J = {0.0, 0.0};
      out.motion_finished = true;
      return out;
    }
    for (double v : out.tau_J) peak = std::fmax(peak, std::fabs(v));
    out.motion_finished = time >= info.tf + 1.0;  // hold the goal for 1 s after the plan ends
    return out;
  };
  const size_t calls = stand_in::control(plant, callback);
  if (failed) {
    std::fprintf(stderr, "hrc_online_step failed: %s\n", hrc_last_error());
    return 1;
  }
  const auto p = plant.position();
  std::printf("franka_style: %zu callbacks, t = %.3f s, peak |tau| %.2f N m, end effector at (%.4f, %.4f) m\n",
              calls, time, peak, p[0], p[1]);
  hrc_online_free(ctl);
  const double e = std::hypot(p[0] - 1.0, p[1] - 0.3);
  if (e > 0.05) {
    std::fprintf(stderr, "did not reach the human's target (1.0, 0.3): %.3f m away\n", e);
    return 1;
  }
  return 0;
}
