// Environment steps per second collected through the ROS nodes (HalfCheetah, K simulators of 8
// environments each, lockstep, the trainer's sampling included) next to the same collection
// in one process without ROS (one pool of K x 8 environments, the same threads), the trainer's
// own CPU time per collected step (so the steps/s one trainer can absorb, 1 / that cost), where
// the nodes' extra time goes, and the round-trip latency of get_action.
//
// A shared machine's speed drifts by more than the difference measured, so the two are
// measured in alternation: `rounds` rounds of `rollouts` rollouts through the nodes, then the
// node processes are stopped (SIGSTOP) while the same collection runs in this process, then
// resumed (SIGCONT; the rollout they were in is not counted). Each round gives a ratio; the
// table gives their median and range.
//
// Run through launch/bench_collection.launch (it starts the simulators and ppos_trainer, over
// TCPROS or in one nodelet manager, with rollouts long enough that no update interrupts the
// measurement):
//   roslaunch ppos bench_collection.launch nodelet:=false
//   roslaunch ppos bench_collection.launch num_sims:=2
//   roslaunch ppos bench_collection.launch nodelet:=true

#include <ros/ros.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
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

/// Context switches (voluntary + involuntary) of every thread of process `pid` so far: their
/// wake-ups and preemptions; 0 when /proc cannot be read.
double context_switches(int pid) {
  double total = 0.0;
  std::error_code ec;
  for (const auto& task :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream in(task.path() / "status");
    for (std::string line; std::getline(in, line);) {
      if (line.find("ctxt_switches:") != std::string::npos) {
        total += std::stod(line.substr(line.find(':') + 1));
      }
    }
  }
  return total;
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
  const int rollouts = pnh.param("rollouts", 4);
  const int rounds = pnh.param("rounds", 5);
  std::vector<std::string> sim_processes;
  pnh.getParam("sim_processes", sim_processes);
  const int num_threads = pnh.param("num_threads", 2);
  const int sim_threads = pnh.param("sim_threads", num_threads);
  const bool cpu_affinity = pnh.param("cpu_affinity", false);
  int trainer_pid = -1;
  std::vector<int> node_pids;  // every process of the node side: stopped during in-process runs
  std::vector<CpuSample> cpu;
  const auto find_pids = [&] {
    if (!trainer_process.empty() && trainer_pid < 0)
      trainer_pid = ppos::nodes::node_pid(trainer_process);
    if (node_pids.size() < sim_processes.size() + (trainer_pid > 0 ? 1 : 0)) {
      node_pids.clear();
      for (const std::string& name : sim_processes) {
        const int pid = ppos::nodes::node_pid(name);
        if (pid > 0 && std::find(node_pids.begin(), node_pids.end(), pid) == node_pids.end())
          node_pids.push_back(pid);
      }
      if (trainer_pid > 0 &&
          std::find(node_pids.begin(), node_pids.end(), trainer_pid) == node_pids.end())
        node_pids.push_back(trainer_pid);
    }
  };
  std::vector<double> round_nodes, round_local, round_ratio, local_rates, sim_cpu_per_step;
  std::vector<double> local_cpu_per_step, switches_per_step;
  for (int round = 0; round < rounds && ros::ok(); ++round) {
    // Through the nodes: `rollouts` rollouts after the one the pause cut (or the warm-up).
    const std::size_t first = rates.size() + 1;
    double sim_cpu_start = -1.0, sim_switches_start = 0.0, steps_start = 0.0;
    while (ros::ok() && rates.size() < first + static_cast<std::size_t>(rollouts)) {
      ros::spinOnce();
      find_pids();
      if (trainer_pid > 0) {
        const double used = process_cpu_seconds(trainer_pid);
        if (used >= 0.0) cpu.push_back({ros::WallTime::now().toSec(), used});
      }
      if (sim_cpu_start < 0.0 && rates.size() == first && !updates.empty()) {
        // The first counted rollout starts: the simulators' CPU and wake-ups from here.
        sim_cpu_start = 0.0;
        for (const std::string& name : sim_processes) {
          const int pid = ppos::nodes::node_pid(name);
          sim_cpu_start += process_cpu_seconds(pid);
          sim_switches_start += context_switches(pid);
        }
        steps_start = updates.back().env_steps;
      }
      ros::WallDuration(0.01).sleep();
    }
    if (!ros::ok()) break;
    double sim_cpu_end = 0.0, sim_switches_end = 0.0;
    for (const std::string& name : sim_processes) {
      const int pid = ppos::nodes::node_pid(name);
      sim_cpu_end += process_cpu_seconds(pid);
      sim_switches_end += context_switches(pid);
    }
    const double steps = updates.back().env_steps - steps_start;
    if (sim_cpu_start >= 0.0 && steps > 0.0 && transport == "tcpros") {
      sim_cpu_per_step.push_back((sim_cpu_end - sim_cpu_start) / steps);
      switches_per_step.push_back((sim_switches_end - sim_switches_start) / steps);
    }
    round_nodes.push_back(
        median(std::vector<double>(rates.begin() + static_cast<long>(first), rates.end())));
    // In this process, with the nodes stopped.
    for (int pid : node_pids) ::kill(pid, SIGSTOP);
    std::vector<double> here;
    const double cpu_before = process_cpu_seconds(::getpid());
    for (int k = 0; k < rollouts; ++k) {
      here.push_back(in_process_rate(8 * num_sims, rollout_steps, 4000, num_threads, cpu_affinity));
    }
    local_cpu_per_step.push_back((process_cpu_seconds(::getpid()) - cpu_before) /
                                 (static_cast<double>(rollouts) * 8 * num_sims * 4000));
    for (int pid : node_pids) ::kill(pid, SIGCONT);
    local_rates.insert(local_rates.end(), here.begin(), here.end());
    round_local.push_back(median(here));
    round_ratio.push_back(round_nodes.back() / round_local.back());
  }
  if (!ros::ok()) return 1;
  const double ros_rate = median(round_nodes);
  const double local_rate = median(round_local);
  // The trainer's cost per collected step over rollout k (k >= 1): its CPU time from the end
  // of update k-1 to the start of update k (updates are not collection, and use several
  // threads), over the steps collected; and its own time breakdown's acting time per step.
  // Rollouts that a pause cut are left out (their CPU time is right, their steps too, but the
  // interpolation between samples is not): those longer than twice the median.
  std::vector<double> cpu_per_step, acting_per_step;
  for (std::size_t k = 1; k < updates.size(); ++k) {
    const double steps = updates[k].env_steps - updates[k - 1].env_steps;
    if (steps <= 0.0) continue;
    acting_per_step.push_back((updates[k].acting_seconds - updates[k - 1].acting_seconds) / steps);
    if (cpu.size() < 2) continue;
    const double start = updates[k - 1].arrival;
    const double end = updates[k].arrival - updates[k].update_seconds;
    if (end - start > 2.0 * steps / ros_rate) continue;  // paused in between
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

  std::printf(
      "\nppos_bench_nodes (%s%s): HalfCheetah, %d simulator(s) x 8 envs, %d sim threads each, "
      "lockstep, sampling included; in one process: one pool of %d envs, %d threads\n",
      transport.c_str(), cpu_affinity ? ", cpu_affinity" : "", num_sims, sim_threads, 8 * num_sims,
      num_threads);
  std::printf("  through the nodes   %10.0f env steps/s (median of %zu rounds of %d rollouts)\n",
              ros_rate, round_nodes.size(), rollouts);
  std::printf("  in one process      %10.0f env steps/s (median of %zu rounds of %d runs)\n",
              local_rate, round_local.size(), rollouts);
  const double ratio = median(round_ratio);
  std::printf(
      "  ratio per round     %10.1f %%  median, range %.1f %% to %.1f %% over %zu rounds "
      "(targets: %s)\n",
      100.0 * ratio, 100.0 * *std::min_element(round_ratio.begin(), round_ratio.end()),
      100.0 * *std::max_element(round_ratio.begin(), round_ratio.end()), round_ratio.size(),
      num_sims == 1 ? "70% over TCPROS, 90% with nodelets" : "90% with 2 simulators over TCPROS");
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
      transport.c_str(), num_sims, 8 * num_sims, ros_rate, local_rate, 100.0 * ratio, cost_text,
      1e6 * acting, limit_text, feeds_text);
  if (!sim_cpu_per_step.empty() && !local_cpu_per_step.empty()) {
    // Where the nodes' time goes, per collected step: CPU of the simulators and of the trainer
    // against this process doing both jobs, and the simulators' wake-ups (context switches).
    const double sim_cost = median(sim_cpu_per_step), here = median(local_cpu_per_step);
    std::printf(
        "\n  where the time goes, per env step: in one process %.2f us of CPU; through the nodes "
        "%.2f us (simulators %.2f + trainer %.2f), %.2f us more; the simulators wake %.3f times "
        "per env step (%.1f per lockstep of their %d envs); wall time per env step: in one process "
        "%.2f us, through the nodes %.2f us\n",
        1e6 * here, 1e6 * (sim_cost + cost), 1e6 * sim_cost, 1e6 * cost,
        1e6 * (sim_cost + cost - here), median(switches_per_step), median(switches_per_step) * 8, 8,
        1e6 / local_rate, 1e6 / ros_rate);
  }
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
