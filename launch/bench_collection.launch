<!-- Benchmark of collection through the nodes against one process, and of get_action, in
     alternation: `rounds` rounds of `rollouts` rollouts through the nodes, each followed by the
     same collection in ppos_bench_nodes's process while the node processes are stopped
     (SIGSTOP), so that each side has the machine to itself and both see its same state:
       roslaunch ppos bench_collection.launch nodelet:=false   (TCPROS)
       roslaunch ppos bench_collection.launch cpu_affinity:=true   (TCPROS, pinned)
       roslaunch ppos bench_collection.launch nodelet:=true    (one nodelet manager)
       roslaunch ppos bench_collection.launch num_sims:=2      (2 simulators of 8 environments, TCPROS)
     With num_sims:=K the in-process figure is one pool of K x 8 environments on num_threads
     threads, against K simulators of num_threads / K threads each (at least 1), and the table
     gives the trainer's CPU time per collected step (TCPROS only: in a nodelet manager the
     simulators share its process), 1 / that (the steps/s one trainer could absorb) and how
     many simulators at this run's rate that is.
     Everything runs in the namespace ppos_bench, apart from a training's /ppos_sim and /ppos_trainer
     (and so do the simulators' frames: ppos_bench/env0/<body>, tf off by tf_rate:=0). -->
<launch>
  <arg name="nodelet" default="false" doc="run both nodes in one nodelet manager"/>
  <arg name="cpu_affinity" default="false" doc="TCPROS: pin the lockstep threads to CPU 0 and the workers to CPU 1.. (the in-process run likewise)"/>
  <arg name="num_threads" default="2" doc="threads of the in-process pool, and of the simulators together (train.launch num_threads)"/>
  <arg name="num_sims" default="1" doc="simulators of 8 environments each (train.launch num_sims)"/>
  <!-- As train.launch shares num_threads out among its simulators. -->
  <arg name="sim_threads" value="$(eval max(1, int(num_threads) // int(num_sims)) if str(num_sims).isdigit() and int(num_sims) > 0 else 1)"/>
  <arg name="rollout_steps" default="4000" doc="32,000 env steps per rollout: no update during a measurement"/>
  <arg name="rollouts" default="4" doc="rollouts measured per round (after the one each pause cuts)"/>
  <arg name="rounds" default="5" doc="rounds of nodes, then one process"/>
  <arg name="check_num_sims" value="$(eval 1 if str(num_sims).isdigit() and int(num_sims) > 0 else int('bench_collection.launch: num_sims:=%s must be a positive integer' % num_sims))"/>
  <group ns="ppos_bench">
    <include file="$(find ppos)/launch/train.launch">
      <arg name="task" value="HalfCheetah"/>
      <arg name="preset" value="default"/>
      <arg name="nodelet" value="$(arg nodelet)"/>
      <arg name="cpu_affinity" value="$(arg cpu_affinity)"/>
      <arg name="num_threads" value="$(arg num_threads)"/>
      <arg name="num_sims" value="$(arg num_sims)"/>
      <arg name="total_steps" value="$(eval (rounds * (rollouts + 1) + 3) * 8 * int(num_sims) * int(rollout_steps))"/>
      <arg name="shutdown_when_done" value="false"/>
      <arg name="epochs" value="0"/>
      <arg name="tf_rate" value="0"/>
      <arg name="checkpoint" value="/tmp/$(anon ppos_bench).ckpt"/>
      <arg name="checkpoint_every" value="0"/>
      <arg name="output" value="log"/>
    </include>
    <param name="ppos_trainer/rollout_steps" value="$(arg rollout_steps)"/>
    <!-- The learner that the in-process run builds (PpoConfig's defaults: 1 x 128 ReLU), so that
         both sides sample actions at the same cost. -->
    <param name="ppos_trainer/actor_hidden" type="yaml" value="[128]"/>
    <param name="ppos_trainer/critic_hidden" type="yaml" value="[128]"/>
    <param name="ppos_trainer/activation" value="relu"/>
    <!-- Fixed-length rollouts counted in environment steps (the paper preset counts gradient
         steps over rollouts of whole episodes). -->
    <param name="ppos_trainer/rollout_episodes" value="0"/>
    <param name="ppos_trainer/budget_unit" value="env_steps"/>
    <node pkg="ppos" type="ppos_bench_nodes" name="ppos_bench_nodes" output="screen" required="true" clear_params="true">
      <!-- ppos_bench_nodes names the trainer's topics and services absolutely. -->
      <remap from="/ppos_trainer/updates" to="/ppos_bench/ppos_trainer/updates"/>
      <remap from="/ppos_trainer/get_action" to="/ppos_bench/ppos_trainer/get_action"/>
      <param name="transport" value="$(eval 'nodelet' if nodelet else 'tcpros')"/>
      <param name="rollout_steps" value="$(arg rollout_steps)"/>
      <param name="rollouts" value="$(arg rollouts)"/>
      <param name="rounds" value="$(arg rounds)"/>
      <!-- The processes stopped while this one measures: the simulators (or the manager). -->
      <param name="sim_processes" type="yaml" value="$(eval '[/ppos_bench/ppos_manager]' if nodelet else ('[/ppos_bench/ppos_sim]' if int(num_sims) == 1 else '[' + ', '.join('/ppos_bench/ppos_sim_%d' % k for k in range(int(num_sims))) + ']'))"/>
      <param name="num_threads" value="$(arg num_threads)"/>
      <param name="sim_threads" value="$(arg sim_threads)"/>
      <param name="num_sims" value="$(arg num_sims)"/>
      <param name="trainer_process" value="$(eval '' if nodelet else '/ppos_bench/ppos_trainer')"/>
      <param name="cpu_affinity" value="$(arg cpu_affinity)"/>
    </node>
  </group>
</launch>
