// A consumer of the installed hrc C library: checks that the library loaded at run time is the one
// the header describes, then runs 1000 ticks of the online controller of a scenario in closed loop
// with hrc's model of the same robot as the plant (no human force; semi-implicit Euler).
//   hrc_consumer <scenario.toml> [robot] [q0 as comma-separated radians]
// robot: planar2 (default; q0 defaults to the end effector at (0.5, 0.8), the planar scenarios'
// start) or panda (give the scenario's sim.q0). Exit 0 on success, 1 on any failure.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <hrc.h>

namespace {

bool ok(HrcStatus s, const char* what) {
  if (s < 0) {
    std::fprintf(stderr, "%s failed: %s (%s)\n", what, hrc_status_name(s), hrc_last_error());
    return false;
  }
  return true;
}

std::vector<double> parse_q0(const char* text) {
  std::vector<double> q;
  for (const char* p = text; *p;) {
    char* end = nullptr;
    q.push_back(std::strtod(p, &end));
    p = (*end == ',') ? end + 1 : end;
    if (end == p && *p) break;
  }
  return q;
}

// 1000 closed-loop ticks; false (with a message) on a failed call or a non-finite value.
bool run(HrcOnline* ctl, HrcRobot* arm, const HrcOnlineInfo& info, std::vector<double> q) {
  const size_t n = info.dof;
  std::vector<double> qd(n, 0.0), tau(n, 0.0), qdd(n, 0.0);
  const double wrench[6] = {0, 0, 0, 0, 0, 0};
  double peak = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = info.t0 + k * info.dt;
    if (!ok(hrc_online_step(ctl, t, q.data(), qd.data(), wrench, 6, tau.data(), n),
            "hrc_online_step") ||
        !ok(hrc_robot_forward_dynamics(arm, q.data(), qd.data(), tau.data(), qdd.data(), n),
            "hrc_robot_forward_dynamics")) {
      std::fprintf(stderr, "at tick %d\n", k);
      return false;
    }
    for (size_t i = 0; i < n; ++i) {
      qd[i] += qdd[i] * info.dt;
      q[i] += qd[i] * info.dt;
      peak = std::fmax(peak, std::fabs(tau[i]));
      if (!std::isfinite(q[i]) || !std::isfinite(tau[i])) {
        std::fprintf(stderr, "non-finite state at tick %d\n", k);
        return false;
      }
    }
  }
  // The telemetry of the last tick through the installed header (struct_size checked by hrc).
  HrcOnlineState st{};
  st.struct_size = sizeof st;
  if (!ok(hrc_online_state(ctl, &st), "hrc_online_state")) return false;
  if (st.ticks != 1000 || st.dof != n || st.phase != HRC_PHASE_TRACKING) {
    std::fprintf(stderr, "hrc_online_state: %llu ticks, dof %zu, phase %d\n",
                 static_cast<unsigned long long>(st.ticks), st.dof, st.phase);
    return false;
  }
  std::printf("1000 ticks, dof %zu, peak |tau| %.2f N m, x_ref (%.3f, %.3f, %.3f) m\n", n, peak,
              st.x_ref[0], st.x_ref[1], st.x_ref[2]);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const unsigned header = HRC_VERSION_MAJOR * 10000u + HRC_VERSION_MINOR * 100u + HRC_VERSION_PATCH;
  if (hrc_abi_version() != header) {
    std::fprintf(stderr, "hrc_abi_version() = %u, the header says %u\n", hrc_abi_version(), header);
    return 1;
  }
  const char* path = argc > 1 ? argv[1] : "handover_change.toml";
  const std::string robot = argc > 2 ? argv[2] : "planar2";
  std::vector<double> q0;
  if (argc > 3) {
    q0 = parse_q0(argv[3]);
  } else {
    const double c2 = (0.5 * 0.5 + 0.8 * 0.8 - 2.0) / 2.0, q2 = std::acos(c2);
    q0 = {std::atan2(0.8, 0.5) - std::atan2(std::sin(q2), 1.0 + std::cos(q2)), q2};
  }
  std::printf("hrc %s (ABI %u), %s on %s: ", hrc_version(), hrc_abi_version(), path, robot.c_str());

  HrcScenario* scenario = nullptr;
  if (!ok(hrc_scenario_from_file(path, &scenario), "hrc_scenario_from_file")) return 1;
  HrcOnline* ctl = nullptr;
  const bool made = ok(hrc_online_new(scenario, &ctl), "hrc_online_new");
  hrc_scenario_free(scenario);
  if (!made) return 1;
  HrcOnlineInfo info{};
  info.struct_size = sizeof info;
  HrcRobot* arm = nullptr;
  bool good = ok(hrc_online_info(ctl, &info), "hrc_online_info") &&
              ok(hrc_robot_new(robot.c_str(), &arm), "hrc_robot_new");
  if (good && q0.size() != info.dof) {
    std::fprintf(stderr, "q0 has %zu values, the controller %zu joints\n", q0.size(), info.dof);
    good = false;
  }
  good = good && run(ctl, arm, info, q0);
  hrc_robot_free(arm);
  hrc_online_free(ctl);
  return good ? 0 : 1;
}
