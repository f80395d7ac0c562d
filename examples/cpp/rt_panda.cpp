// The Panda's online controller in a paced 1 kHz loop with the re-plan on a background thread
// (issue #26): clock_nanosleep to absolute deadlines (CLOCK_MONOTONIC), scenarios/
// panda_handover_change.toml closed on a simulated 7-DOF Panda (the C ABI's robot functions) and a
// human who changes the hand-over point at t = 2 s, so that re-sweeps run during the loop. Prints
// the hrc_online_step call time (p50, p99, p99.9, max; all ticks, the ticks while a re-sweep is in
// progress, and the deciding ticks, which hand the plan to the worker), the wake-up jitter and the
// re-sweeps completed, and writes them to JSON. Timing is printed, never checked: the exit status
// is 1 only when a call fails or the arm misses the target.
//
//   rt_panda [scenario.toml] [out.json] [--mode background|time_sliced|in_tick] [--no-sleep]
//            [--spin-us N]
//
// --spin-us N sleeps to N µs before each deadline and spins (reads CLOCK_MONOTONIC) for the rest,
// so that the tick starts on a core that has not gone idle (1000: never sleep, spin the whole
// period). Default 0: sleep to the deadline.
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "hrc.h"
#include "plant.hpp"

namespace {

constexpr int kDof = 7;
using Joints = std::array<double, kDof>;

double now_us(clockid_t clock = CLOCK_MONOTONIC) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// The simulated Panda (ABA through hrc_robot_forward_dynamics, semi-implicit Euler in 10 sub-steps
// per tick) and the scenario's human: K_d f' + K_p f = k_h (x* - x), x* = task.xf, moved by
// [human_agent] intent_offset at intent_change_time. Fixed-size buffers: no allocation per tick.
struct PandaPlant {
  HrcRobot* robot = nullptr;
  Joints q{}, qd{};
  std::array<double, 3> f{};       // the human's force on the tool, N (base axes)
  std::array<double, 3> target{0.55, 0.25, 0.25};
  static constexpr std::array<double, 3> kOffset{-0.10, 0.12, 0.10};
  static constexpr double kChange = 2.0, kH = 20.0, kD = 0.2, kP = 1.0;

  explicit PandaPlant(const Joints& q0) : q(q0) {
    example::check(hrc_robot_new("panda", &robot), "hrc_robot_new");
  }
  ~PandaPlant() { hrc_robot_free(robot); }
  PandaPlant(const PandaPlant&) = delete;
  PandaPlant& operator=(const PandaPlant&) = delete;

  std::array<double, 3> position() {
    std::array<double, 3> p{};
    example::check(hrc_robot_ee_position(robot, q.data(), kDof, p.data()), "hrc_robot_ee_position");
    return p;
  }
  std::array<double, 3> moved_target() const {
    return {target[0] + kOffset[0], target[1] + kOffset[1], target[2] + kOffset[2]};
  }

  void step(double t, double dt, const Joints& tau) {
    const int n = 10;
    const double h = dt / n;
    std::array<double, 6 * kDof> j{};
    for (int s = 0; s < n; ++s) {
      const double ts = t + s * h;
      const auto goal = ts < kChange ? target : moved_target();
      const auto x = position();
      for (int a = 0; a < 3; ++a) f[a] += h * (kH * (goal[a] - x[a]) - kP * f[a]) / kD;
      example::check(hrc_robot_jacobian(robot, q.data(), kDof, j.data(), j.size()), "hrc_robot_jacobian");
      Joints total{}, qdd{};
      for (int c = 0; c < kDof; ++c) {
        total[c] = tau[c];
        for (int a = 0; a < 3; ++a) total[c] += j[6 * c + a] * f[a];  // tau + J^T f
      }
      example::check(hrc_robot_forward_dynamics(robot, q.data(), qd.data(), total.data(), qdd.data(), kDof),
                     "hrc_robot_forward_dynamics");
      for (int i = 0; i < kDof; ++i) {
        qd[i] += qdd[i] * h;
        q[i] += qd[i] * h;
      }
    }
  }
};

struct Percentiles {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
  size_t n = 0;
};

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.n = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)]; };
  p.p50 = at(0.5), p.p99 = at(0.99), p.p999 = at(0.999), p.max = v.back();
  return p;
}

HrcOnline* open(const std::string& path) {
  HrcScenario* sc = nullptr;
  example::check(hrc_scenario_from_file(path.c_str(), &sc), "hrc_scenario_from_file");
  HrcOnline* h = nullptr;
  example::check(hrc_online_new(sc, &h), "hrc_online_new");
  hrc_scenario_free(sc);
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "scenarios/panda_handover_change.toml", json = "rt_panda.json", mode = "background";
  bool sleep = true;
  long spin_ns = 0;
  int pos = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-sleep") == 0) {
      sleep = false;
    } else if (std::strcmp(argv[i], "--mode") == 0 && i + 1 < argc) {
      mode = argv[++i];
    } else if (std::strcmp(argv[i], "--spin-us") == 0 && i + 1 < argc) {
      char* end = nullptr;
      const long us = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || us < 0 || us > 1000) {
        std::fprintf(stderr, "--spin-us %s: expected an integer number of microseconds in [0, 1000]\n", argv[i]);
        return 2;
      }
      spin_ns = us * 1000;
    } else if (pos++ == 0) {
      path = argv[i];
    } else {
      json = argv[i];
    }
  }
  const int code = mode == "background" ? HRC_REPLAN_BACKGROUND
                   : mode == "time_sliced" ? HRC_REPLAN_TIME_SLICED
                   : mode == "in_tick"     ? HRC_REPLAN_IN_TICK
                                           : -1;
  if (code < 0) {
    std::fprintf(stderr, "--mode %s: expected background, time_sliced or in_tick\n", mode.c_str());
    return 2;
  }

  // Setup (allocates; before the loop): the start posture is the controller's q_d(0), the IK of
  // task.x0 near sim.q0 (as the scenario's start_on_reference), from one tick of a probe handle.
  const Joints q0{0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398};
  Joints start = q0;
  {
    HrcOnline* probe = open(path);
    Joints zero{}, tau{};
    const double f0[3] = {0.0, 0.0, 0.0};
    example::check(hrc_online_step(probe, 0.0, q0.data(), zero.data(), f0, 3, tau.data(), kDof), "probe step");
    HrcOnlineState st{};
    st.struct_size = sizeof(HrcOnlineState);
    example::check(hrc_online_state(probe, &st), "hrc_online_state");
    std::copy(st.q_d, st.q_d + kDof, start.begin());
    hrc_online_free(probe);
  }
  HrcOnline* ctl = open(path);
  example::check(hrc_online_set_replan_mode(ctl, code), "hrc_online_set_replan_mode");
  HrcOnlineInfo info{};
  info.struct_size = sizeof(HrcOnlineInfo);
  example::check(hrc_online_info(ctl, &info), "hrc_online_info");
  PandaPlant plant(start);
  const double hold_s = 1.0;
  const size_t ticks = static_cast<size_t>((info.tf - info.t0 + hold_s) / info.dt + 0.5);
  std::vector<double> step_us, resweep_us, jitter_us, cpu_us, resweep_cpu_us, decide_us;
  for (auto* v : {&step_us, &resweep_us, &jitter_us, &cpu_us, &resweep_cpu_us, &decide_us}) v->reserve(ticks);
  bool was_resweeping = false;
  HrcOnlineState st{};
  st.struct_size = sizeof(HrcOnlineState);
  Joints tau{};

  // The loop: nothing below allocates (the vectors were reserved).
  const long period_ns = static_cast<long>(info.dt * 1e9 + 0.5);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (size_t k = 0; k < ticks; ++k) {
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) next.tv_nsec -= 1000000000L, ++next.tv_sec;
    if (sleep) {
      timespec wake = next;
      wake.tv_nsec -= spin_ns;
      while (wake.tv_nsec < 0) wake.tv_nsec += 1000000000L, --wake.tv_sec;
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) != 0) {
      }
      const double deadline_us = static_cast<double>(next.tv_sec) * 1e6 + next.tv_nsec * 1e-3;
      while (spin_ns > 0 && now_us() < deadline_us) {
      }
      const double late = now_us() - deadline_us;
      jitter_us.push_back(late);
    }
    const double t = info.t0 + static_cast<double>(k) * info.dt;
    const double c = now_us(CLOCK_THREAD_CPUTIME_ID);
    const double a = now_us();
    const HrcStatus s = hrc_online_step(ctl, t, plant.q.data(), plant.qd.data(), plant.f.data(), 3,
                                        tau.data(), kDof);
    const double us = now_us() - a;
    const double cpu = now_us(CLOCK_THREAD_CPUTIME_ID) - c;
    example::check(s, "hrc_online_step");
    example::check(hrc_online_state(ctl, &st), "hrc_online_state");
    step_us.push_back(us);
    cpu_us.push_back(cpu);
    if (st.resweep_in_progress) resweep_us.push_back(us), resweep_cpu_us.push_back(cpu);
    // The deciding tick: the first with a re-sweep in progress (it hands the plan to the worker).
    if (st.resweep_in_progress && !was_resweeping) decide_us.push_back(us);
    was_resweeping = st.resweep_in_progress;
    plant.step(t, info.dt, tau);
  }

  const auto all = percentiles(step_us), during = percentiles(resweep_us), jit = percentiles(jitter_us);
  const auto all_cpu = percentiles(cpu_us), during_cpu = percentiles(resweep_cpu_us);
  const auto decide = percentiles(decide_us);
  const auto p = plant.position();
  const auto g = plant.moved_target();
  const double miss = std::sqrt((p[0] - g[0]) * (p[0] - g[0]) + (p[1] - g[1]) * (p[1] - g[1]) +
                                (p[2] - g[2]) * (p[2] - g[2]));
  std::printf("rt_panda: %zu ticks of %.1f ms, replan mode %s, %s, spin %ld us\n", ticks, info.dt * 1e3,
              mode.c_str(), sleep ? "paced (clock_nanosleep, absolute deadlines)" : "back to back",
              spin_ns / 1000);
  std::printf("re-sweeps completed %zu (failed %zu); ticks with a re-sweep in progress %zu\n", st.replans,
              st.failed_replans, during.n);
  std::printf("hrc_online_step us, all ticks:        p50 %.2f  p99 %.2f  p99.9 %.2f  max %.1f\n", all.p50,
              all.p99, all.p999, all.max);
  std::printf("hrc_online_step us, during re-sweeps: p50 %.2f  p99 %.2f  p99.9 %.2f  max %.1f\n", during.p50,
              during.p99, during.p999, during.max);
  std::printf("hrc_online_step us, deciding ticks:   p50 %.2f  max %.1f  (%zu)\n", decide.p50, decide.max,
              decide.n);
  std::printf("thread CPU time us, all ticks:       p50 %.2f  p99 %.2f  p99.9 %.2f  max %.1f\n", all_cpu.p50,
              all_cpu.p99, all_cpu.p999, all_cpu.max);
  std::printf("thread CPU time us, during re-sweeps: p50 %.2f  p99 %.2f  p99.9 %.2f  max %.1f\n",
              during_cpu.p50, during_cpu.p99, during_cpu.p999, during_cpu.max);
  if (sleep) {
    std::printf("wake-up jitter us:                    p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f\n", jit.p50,
                jit.p99, jit.p999, jit.max);
  }
  std::printf("tool at (%.4f, %.4f, %.4f) m, %.1f mm from the moved hand-over point\n", p[0], p[1], p[2],
              miss * 1e3);
  if (FILE* f = std::fopen(json.c_str(), "w")) {
    auto put = [&](const char* name, const Percentiles& q, const char* end) {
      std::fprintf(f, "  \"%s\": {\"n\": %zu, \"p50\": %.3f, \"p99\": %.3f, \"p99_9\": %.3f, \"max\": %.3f}%s\n",
                   name, q.n, q.p50, q.p99, q.p999, q.max, end);
    };
    std::fprintf(f, "{\n  \"ticks\": %zu,\n  \"mode\": \"%s\",\n  \"paced\": %s,\n  \"spin_us\": %ld,\n  \"replans\": %zu,\n",
                 ticks, mode.c_str(), sleep ? "true" : "false", spin_ns / 1000, st.replans);
    put("step_us", all, ",");
    put("step_us_during_resweep", during, ",");
    put("cpu_us", all_cpu, ",");
    put("cpu_us_during_resweep", during_cpu, ",");
    put("step_us_deciding_tick", decide, ",");
    put("jitter_us", jit, ",");
    std::fprintf(f, "  \"final_miss_m\": %.6f\n}\n", miss);
    std::fclose(f);
  }
  hrc_online_free(ctl);
  if (st.replans == 0 || miss > 0.05) {
    std::fprintf(stderr, "rt_panda: expected at least one re-sweep and the tool within 5 cm of the target\n");
    return 1;
  }
  return 0;
}
