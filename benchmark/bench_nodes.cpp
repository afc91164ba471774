// Environment steps per second collected through the ROS nodes (HalfCheetah, K simulators of 8
// environments each, lockstep, the trainer's sampling included) next to the same collection
// in one process without ROS (one pool of K x 8 environments, the same threads), the trainer's
// own CPU time per collected step (so the steps/s one trainer can absorb, 1 / that cost), and
// the round-trip latency of get_action.
//
// Run through launch/bench_collection.launch (it starts the simulators and ppos_trainer, over
// TCPROS or in one nodelet manager, with rollouts long enough that no update interrupts the
// measurement):
//   roslaunch ppos bench_collection.launch nodelet:=false
//   roslaunch ppos bench_collection.launch num_sims:=2
//   roslaunch ppos bench_collection.launch nodelet:=true

#include <ros/ros.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "ppos/GetAction.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/online_trainer.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/thread_affinity.hpp"
#include "ppos/ros/node_pid.hpp"

namespace {

/// Collection without ROS: the same pool (`num_envs` environments) and trainer loop in this
/// process. Returns steps/s.
double in_process_rate(int num_envs, int rollout_steps, int batches, int num_threads,
                       bool cpu_affinity) {
  ppos::envs::EnvPool pool("HalfCheetah", num_envs, num_threads, 0);
  if (cpu_affinity) {
    // As train.launch cpu_affinity:=true places the nodes: this thread (the nodes' lockstep
    // threads) on CPU 0, the workers on CPUs 1...
    ppos::envs::pin_current_thread(0);
    std::vector<int> cpus;
    for (int c = 1; c < std::max(2, num_threads); ++c) cpus.push_back(c);
    pool.pin_workers(cpus);
  }
  ppos::core::PpoConfig config;
  config.num_envs = num_envs;
  config.rollout_steps = rollout_steps;
  config.total_steps = 100000000;
  const auto& t = pool.task(0);
  ppos::core::OnlineTrainer trainer(
      ppos::core::PpoAgent(
          config, pool.obs_dim(), pool.act_dim(),
          Eigen::Map<const ppos::core::Vector>(t.action_low().data(), pool.act_dim()),
          Eigen::Map<const ppos::core::Vector>(t.action_high().data(), pool.act_dim())),
      pool.num_reward_terms());
  std::vector<double> obs(static_cast<std::size_t>(num_envs * pool.obs_dim()));
  ppos::envs::StepBatch batch;
  pool.reset(obs.data());
  ppos::core::EnvStepView view;
  view.is_reset = true;
  view.observations = obs.data();
  const ppos::core::Matrix* actions = trainer.step(0, view).actions;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < batches; ++k) {
    pool.step(actions->data(), batch);
    view.is_reset = false;
    view.observations = batch.obs.data();
    view.rewards = batch.reward.data();
    view.terminated = batch.terminated.data();
    view.truncated = batch.truncated.data();
    view.final_observations = batch.final_obs.data();
    view.reward_terms = batch.reward_terms.data();
    actions = trainer.step(0, view).actions;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return static_cast<double>(num_envs) * batches / seconds;
}

/// CPU time (user + system, all threads) that process `pid` has used so far, in seconds; a
/// negative value when /proc/PID/stat cannot be read.
double process_cpu_seconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The command name (field 2) may hold spaces: the fields counted from its closing ')'.
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double utime = 0.0, stime = 0.0;
  for (int k = 3; k <= 15 && fields >> field; ++k) {  // fields 14 and 15: utime, stime (ticks)
    if (k == 14) utime = std::stod(field);
    if (k == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

/// A sample of a process's CPU time: at wall-clock `wall` (s), `cpu` seconds used.
struct CpuSample {
  double wall, cpu;
};

/// The CPU time at wall-clock `t`, interpolated between the samples (sorted by wall).
double cpu_at(const std::vector<CpuSample>& samples, double t) {
  const auto after = std::lower_bound(samples.begin(), samples.end(), t,
                                      [](const CpuSample& s, double w) { return s.wall < w; });
  if (after == samples.begin()) return samples.front().cpu;
  if (after == samples.end()) return samples.back().cpu;
  const CpuSample& a = *(after - 1);
  const CpuSample& b = *after;
  return a.cpu + (b.cpu - a.cpu) * (t - a.wall) / std::max(1e-9, b.wall - a.wall);
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

double median(const std::vector<double>& v) {
  return percentile(v, 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "ppos_bench_nodes");
  ros::NodeHandle nh, pnh("~");
  const std::string transport = pnh.param<std::string>("transport", "tcpros");
  const int rollout_steps = pnh.param("rollout_steps", 4000);
  const int num_sims = pnh.param("num_sims", 1);
  // The process whose CPU time is the trainer's: its node (TCPROS) or its nodelet manager,
  // which also runs the simulators (then no trainer figure).
  const std::string trainer_process = pnh.param<std::string>("trainer_process", "");

  // 1. Through the nodes: the trainer reports the collection rate of each rollout, after its
  //    update; its CPU time is sampled meanwhile.
  struct Update {
    double arrival;         // wall-clock s
    double env_steps;       // so far
    double update_seconds;  // the update's wall-clock time, just before `arrival`
    double acting_seconds;  // the trainer's choosing actions and storing steps, so far
  };
  std::vector<double> rates;
  std::vector<Update> updates;
  ros::Subscriber sub = nh.subscribe<ppos::UpdateStats>(
      "/ppos_trainer/updates", 10, [&](const ppos::UpdateStats::ConstPtr& m) {
        rates.push_back(m->steps_per_second);
        updates.push_back({ros::WallTime::now().toSec(), static_cast<double>(m->env_steps),
                           m->update_seconds, m->acting_seconds});
      });
  const int rollouts = pnh.param("rollouts", 6);
  int trainer_pid = -1;
  std::vector<CpuSample> cpu;
  while (ros::ok() && static_cast<int>(rates.size()) < rollouts) {
    ros::spinOnce();
    if (!trainer_process.empty() && trainer_pid < 0)
      trainer_pid = ppos::nodes::node_pid(trainer_process);
    if (trainer_pid > 0) {
      const double used = process_cpu_seconds(trainer_pid);
      if (used >= 0.0) cpu.push_back({ros::WallTime::now().toSec(), used});
    }
    ros::WallDuration(0.01).sleep();
  }
  if (!ros::ok()) return 1;
  // The first rollout warms the connections up; the median of the others resists the noise of
  // a shared machine.
  const double ros_rate = median(std::vector<double>(rates.begin() + 1, rates.end()));
  // The trainer's cost per collected step over rollout k (k >= 1): its CPU time from the end
  // of update k-1 to the start of update k (updates are not collection, and use several
  // threads), over the steps collected; and its own time breakdown's acting time per step.
  std::vector<double> cpu_per_step, acting_per_step;
  for (std::size_t k = 1; k < updates.size(); ++k) {
    const double steps = updates[k].env_steps - updates[k - 1].env_steps;
    if (steps <= 0.0) continue;
    acting_per_step.push_back((updates[k].acting_seconds - updates[k - 1].acting_seconds) / steps);
    if (cpu.size() < 2) continue;
    const double start = updates[k - 1].arrival;
    const double end = updates[k].arrival - updates[k].update_seconds;
    cpu_per_step.push_back((cpu_at(cpu, end) - cpu_at(cpu, start)) / steps);
  }

  // 2. get_action round trips, as rosservice-style clients (a new connection per call) and
  //    with a persistent client.
  std::vector<double> obs(17, 0.0);
  const auto time_calls = [&](bool persistent, int calls) {
    std::vector<double> micros;
    ros::ServiceClient client = nh.serviceClient<ppos::GetAction>("/ppos_trainer/get_action", true);
    for (int k = 0; k < calls; ++k) {
      ppos::GetAction srv;
      obs[0] = 0.001 * k;
      srv.request.observation = obs;
      const auto start = std::chrono::steady_clock::now();
      const bool ok =
          persistent ? client.call(srv) : ros::service::call("/ppos_trainer/get_action", srv);
      const double us =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count();
      if (ok && srv.response.success) micros.push_back(us);
    }
    return micros;
  };
  ros::service::waitForService("/ppos_trainer/get_action");
  const std::vector<double> fresh = time_calls(false, 500);
  const std::vector<double> persistent = time_calls(true, 5000);

  // 3. The same collection in one process, as many times; the median likewise.
  std::vector<double> local_rates;
  const int num_threads = pnh.param("num_threads", 2);
  const int sim_threads = pnh.param("sim_threads", num_threads);
  const bool cpu_affinity = pnh.param("cpu_affinity", false);
  for (int k = 1; k < rollouts; ++k) {
    local_rates.push_back(
        in_process_rate(8 * num_sims, rollout_steps, 4000, num_threads, cpu_affinity));
  }
  const double local_rate = median(local_rates);

  std::printf(
      "\nppos_bench_nodes (%s%s): HalfCheetah, %d simulator(s) x 8 envs, %d sim threads each, "
      "lockstep, sampling included; in one process: one pool of %d envs, %d threads\n",
      transport.c_str(), cpu_affinity ? ", cpu_affinity" : "", num_sims, sim_threads, 8 * num_sims,
      num_threads);
  std::printf("  through the nodes   %10.0f env steps/s (median of %zu rollouts)\n", ros_rate,
              rates.size() - 1);
  std::printf("  in one process      %10.0f env steps/s (median of %zu runs)\n", local_rate,
              local_rates.size());
  std::printf(
      "  ratio               %10.1f %%  (targets: %s)\n", 100.0 * ros_rate / local_rate,
      num_sims == 1 ? "70% over TCPROS, 90% with nodelets" : "95% with 2 simulators over TCPROS");
  // The trainer's limit: the steps/s its CPU could absorb at that cost, and how many
  // simulators collecting at this run's per-simulator rate that is.
  const bool have_cpu = transport == "tcpros" && !cpu_per_step.empty();
  const double cost = have_cpu ? median(cpu_per_step) : 0.0;
  const double acting = acting_per_step.empty() ? 0.0 : median(acting_per_step);
  char cost_text[32] = "n/a", limit_text[32] = "n/a", feeds_text[32] = "n/a";
  if (have_cpu && cost > 0.0) {
    std::snprintf(cost_text, sizeof(cost_text), "%.1f us", 1e6 * cost);
    std::snprintf(limit_text, sizeof(limit_text), "%.0f", 1.0 / cost);
    std::snprintf(feeds_text, sizeof(feeds_text), "%.1f", (1.0 / cost) / (ros_rate / num_sims));
  }
  std::printf(
      "\n  | transport | sims | envs | nodes steps/s | in-process steps/s | ratio | trainer CPU "
      "/ step | trainer acting / step | one trainer's limit, steps/s | simulators it feeds |\n"
      "  |---|---|---|---|---|---|---|---|---|---|\n"
      "  | %s | %d | %d | %.0f | %.0f | %.1f %% | %s | %.1f us | %s | %s |\n",
      transport.c_str(), num_sims, 8 * num_sims, ros_rate, local_rate,
      100.0 * ros_rate / local_rate, cost_text, 1e6 * acting, limit_text, feeds_text);
  std::printf(
      "  (trainer CPU / step: user + system time of the trainer process from the end of one "
      "update to the start of the next, over the steps collected, median over %zu rollouts%s; "
      "acting: its own time breakdown; limit: 1 / CPU per step; simulators it feeds: that "
      "limit over this run's rate per simulator)\n",
      cpu_per_step.size(), transport == "tcpros" ? "" : ", n/a in one nodelet manager");
  if (!fresh.empty() && !persistent.empty()) {
    std::printf(
        "  get_action, new connection per call (rosservice-style): median %.0f us, p99 %.0f us "
        "(%zu calls)\n",
        percentile(fresh, 0.5), percentile(fresh, 0.99), fresh.size());
    std::printf(
        "  get_action, persistent client:                         median %.0f us, p99 %.0f us (%zu "
        "calls)\n",
        percentile(persistent, 0.5), percentile(persistent, 0.99), persistent.size());
  }
  std::fflush(stdout);
  return 0;
}
