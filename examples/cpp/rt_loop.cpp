// A 1 kHz control loop around hrc_online_step, paced with std::chrono::steady_clock and
// sleep_until, closed on the example's plant (plant.hpp). Prints the step time and the cycle jitter
// (wake-up time minus the scheduled time) as min / p50 / p99 / max and writes them to JSON.
//
//   rt_loop [scenario.toml] [seconds] [out.json] [--no-sleep]
//
// Defaults: scenarios/handover_change.toml, 10 s, rt_loop.json. --no-sleep runs the ticks back to
// back (for valgrind, where real-time pacing is meaningless).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "hrc.h"
#include "plant.hpp"

using Clock = std::chrono::steady_clock;

struct Stats {
  double min, p50, p99, max;
};

static Stats stats(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double p) { return v[static_cast<size_t>(p * (v.size() - 1) + 0.5)]; };
  return {v.front(), at(0.5), at(0.99), v.back()};
}

int main(int argc, char** argv) {
  std::string scenario_path = "scenarios/handover_change.toml";
  double seconds = 10.0;
  std::string json_path = "rt_loop.json";
  bool sleep = true;
  int pos = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-sleep") == 0) {
      sleep = false;
    } else if (pos == 0) {
      scenario_path = argv[i], ++pos;
    } else if (pos == 1) {
      seconds = std::atof(argv[i]), ++pos;
    } else {
      json_path = argv[i];
    }
  }

  // Setup (allocates; before the loop).
  HrcOnlineInfo info{};
  HrcOnline* ctl = example::open_controller(scenario_path, info);
  example::Plant plant(example::inverse_kinematics(0.5, 0.8));
  const size_t ticks = static_cast<size_t>(seconds / info.dt + 0.5);
  std::vector<double> step_us, jitter_us;
  step_us.reserve(ticks);
  jitter_us.reserve(ticks);
  std::array<double, 2> tau{};
  size_t limited = 0;

  // The loop: nothing below allocates (the vectors were reserved).
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(info.dt));
  auto next = Clock::now() + period;
  for (size_t k = 0; k < ticks; ++k) {
    if (sleep) {
      std::this_thread::sleep_until(next);
      jitter_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - next).count());
    }
    const double t = info.t0 + static_cast<double>(k) * info.dt;
    const auto t0 = Clock::now();
    const HrcStatus s = hrc_online_step(ctl, t, plant.q.data(), plant.qd.data(), plant.wrench.data(),
                                        plant.wrench.size(), tau.data(), tau.size());
    step_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    example::check(s, "hrc_online_step");
    limited += (s == HRC_STATUS_WARN_RATE_LIMITED);
    plant.step(t, info.dt, tau);  // the "robot" moves during the period
    next += period;
  }

  const auto p = plant.position();
  const Stats st = stats(step_us);
  std::printf("rt_loop: %zu ticks of %.1f ms, %zu rate-limited\n", ticks, info.dt * 1e3, limited);
  std::printf("step time  us: min %.2f  p50 %.2f  p99 %.2f  max %.1f\n", st.min, st.p50, st.p99, st.max);
  Stats jt{0, 0, 0, 0};
  if (sleep) {
    jt = stats(jitter_us);
    std::printf("jitter     us: min %.1f  p50 %.1f  p99 %.1f  max %.1f\n", jt.min, jt.p50, jt.p99, jt.max);
  }
  std::printf("end effector at (%.4f, %.4f) m, human target (1.0, 0.3) m\n", p[0], p[1]);
  if (FILE* f = std::fopen(json_path.c_str(), "w")) {
    std::fprintf(f,
                 "{\n  \"ticks\": %zu,\n  \"dt_s\": %g,\n  \"paced\": %s,\n  \"rate_limited_ticks\": %zu,\n"
                 "  \"step_us\": {\"min\": %.3f, \"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f},\n",
                 ticks, info.dt, sleep ? "true" : "false", limited, st.min, st.p50, st.p99, st.max);
    if (sleep) {
      std::fprintf(f, "  \"jitter_us\": {\"min\": %.3f, \"p50\": %.3f, \"p99\": %.3f, \"max\": %.3f},\n", jt.min,
                   jt.p50, jt.p99, jt.max);
    }
    std::fprintf(f, "  \"final_position_m\": [%.6f, %.6f]\n}\n", p[0], p[1]);
    std::fclose(f);
  } else {
    std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
    return 1;
  }
  hrc_online_free(ctl);
  return 0;
}
