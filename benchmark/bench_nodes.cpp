// Environment steps per second collected through the ROS nodes (HalfCheetah, 8 environments,
// lockstep, the trainer's sampling included) next to the same collection in one process
// without ROS, and the round-trip latency of get_action.
//
// Run through launch/bench_collection.launch (it starts ppos_sim and ppos_trainer, over
// TCPROS or in one nodelet manager, with rollouts long enough that no update interrupts the
// measurement):
//   roslaunch ppos bench_collection.launch nodelet:=false
//   roslaunch ppos bench_collection.launch nodelet:=true

#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "ppos/GetAction.h"
#include "ppos/UpdateStats.h"
#include "ppos/core/online_trainer.hpp"
#include "ppos/envs/env_pool.hpp"
#include "ppos/envs/thread_affinity.hpp"

namespace {

/// Collection without ROS: the same pool and trainer loop in this process. Returns steps/s.
double in_process_rate(int rollout_steps, int batches, int num_threads, bool cpu_affinity) {
  ppos::envs::EnvPool pool("HalfCheetah", 8, num_threads, 0);
  if (cpu_affinity) {
    // As train.launch cpu_affinity:=true places the nodes: this thread (the nodes' lockstep
    // threads) on CPU 0, the workers on CPUs 1...
    ppos::envs::pin_current_thread(0);
    std::vector<int> cpus;
    for (int c = 1; c < std::max(2, num_threads); ++c) cpus.push_back(c);
    pool.pin_workers(cpus);
  }
  ppos::core::PpoConfig config;
  config.num_envs = 8;
  config.rollout_steps = rollout_steps;
  config.total_steps = 100000000;
  const auto& t = pool.task(0);
  ppos::core::OnlineTrainer trainer(
      ppos::core::PpoAgent(
          config, pool.obs_dim(), pool.act_dim(),
          Eigen::Map<const ppos::core::Vector>(t.action_low().data(), pool.act_dim()),
          Eigen::Map<const ppos::core::Vector>(t.action_high().data(), pool.act_dim())),
      pool.num_reward_terms());
  std::vector<double> obs(static_cast<std::size_t>(8 * pool.obs_dim()));
  ppos::envs::StepBatch batch;
  pool.reset(obs.data());
  ppos::core::EnvStepView view;
  view.is_reset = true;
  view.observations = obs.data();
  const ppos::core::Matrix* actions = trainer.step(view).actions;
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
    actions = trainer.step(view).actions;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return 8.0 * batches / seconds;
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

  // 1. Through the nodes: the trainer reports the collection rate of each rollout.
  std::vector<double> rates;
  ros::Subscriber sub = nh.subscribe<ppos::UpdateStats>(
      "/ppos_trainer/updates", 10,
      [&](const ppos::UpdateStats::ConstPtr& m) { rates.push_back(m->steps_per_second); });
  const int rollouts = pnh.param("rollouts", 6);
  while (ros::ok() && static_cast<int>(rates.size()) < rollouts) {
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  if (!ros::ok()) return 1;
  // The first rollout warms the connections up; the median of the others resists the noise of
  // a shared machine.
  const double ros_rate = median(std::vector<double>(rates.begin() + 1, rates.end()));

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
  const bool cpu_affinity = pnh.param("cpu_affinity", false);
  for (int k = 1; k < rollouts; ++k) {
    local_rates.push_back(in_process_rate(rollout_steps, 4000, num_threads, cpu_affinity));
  }
  const double local_rate = median(local_rates);

  std::printf(
      "\nppos_bench_nodes (%s%s): HalfCheetah, 8 envs, %d sim threads, lockstep, sampling "
      "included\n",
      transport.c_str(), cpu_affinity ? ", cpu_affinity" : "", num_threads);
  std::printf("  through the nodes   %10.0f env steps/s (median of %zu rollouts)\n", ros_rate,
              rates.size() - 1);
  std::printf("  in one process      %10.0f env steps/s (median of %zu runs)\n", local_rate,
              local_rates.size());
  std::printf("  ratio               %10.1f %%  (targets: 70%% over TCPROS, 90%% with nodelets)\n",
              100.0 * ros_rate / local_rate);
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
