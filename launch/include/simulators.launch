<!-- Simulators index..num_sims-1 of train.launch num_sims:=K (K > 1): simulator k is the node
     ppos_sim_k (sim.launch index:=k; a nodelet in ppos_manager with nodelet:=true), seed + k,
     topics ppos_sim_k/observations and ppos_sim_k/actions. roslaunch has no loop: this file
     starts simulator `index` and includes itself for the next one. Not meant to be run alone. -->
<launch>
  <arg name="index"/>
  <arg name="num_sims"/>
  <arg name="task" doc="a task name, or a task file's absolute path"/>
  <arg name="randomise" default="true" doc="a task file's domain randomisation"/>
  <arg name="seed"/>
  <arg name="num_envs"/>
  <arg name="num_threads" doc="the threads of all num_sims simulators: each has num_threads / num_sims of them (at least 1)"/>
  <arg name="tf_rate"/>
  <arg name="preset_dir" doc="the preset's config directory: its sim.yaml goes to every simulator"/>
  <arg name="nodelet"/>
  <arg name="cpu_affinity"/>
  <arg name="output"/>
  <arg name="use_sim_time" default="false" doc="/use_sim_time: simulator 0 alone publishes /clock"/>
  <arg name="name" value="ppos_sim_$(arg index)"/>
  <!-- K simulators on one host share its threads instead of each taking them all: a worker that
       spins for its next job steals the core another simulator needs (2 simulators of 2 threads
       on 2 cores collected at 64% of one process, of 1 thread at 100-109%). -->
  <arg name="sim_threads" value="$(eval max(1, int(num_threads) // int(num_sims)))"/>
  <!-- cpu_affinity: simulator k from CPU k x sim_threads on, modulo num_threads. -->
  <arg name="first_cpu" value="$(eval int(index) * int(sim_threads) % max(1, int(num_threads)))"/>

  <include unless="$(arg nodelet)" file="$(dirname)/../sim.launch">
    <arg name="index" value="$(arg index)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="randomise" value="$(arg randomise)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="num_envs" value="$(arg num_envs)"/>
    <arg name="num_threads" value="$(arg sim_threads)"/>
    <arg name="tf_rate" value="$(arg tf_rate)"/>
    <arg name="preset_dir" value="$(arg preset_dir)"/>
    <arg name="cpu_affinity" value="$(arg cpu_affinity)"/>
    <arg name="first_cpu" value="$(arg first_cpu)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
  </include>

  <!-- Nodelets publish as their manager: the simulator takes ppos_manager's actions. -->
  <param if="$(arg nodelet)" name="$(arg name)/trainer" value="ppos_manager"/>
  <node if="$(arg nodelet)" pkg="nodelet" type="nodelet" name="$(arg name)" args="load ppos/SimNodelet ppos_manager" output="$(arg output)" required="true" clear_params="true">
    <remap from="observations" to="$(arg name)/observations"/>
    <remap from="actions" to="$(arg name)/actions"/>
    <param name="task" value="$(arg task)"/>
    <param name="randomise" value="$(arg randomise)"/>
    <param name="num_envs" value="$(arg num_envs)"/>
    <param name="num_threads" value="$(arg sim_threads)"/>
    <param name="seed" value="$(eval int(seed) + int(index))"/>
    <rosparam command="load" file="$(arg preset_dir)/sim.yaml"/>
    <param name="mode" value="lockstep"/>
    <param name="tf_rate" value="$(arg tf_rate)"/>
    <!-- One clock per system: simulator 0's (the others' steps keep pace with it). -->
    <param name="publish_clock" value="$(eval use_sim_time and int(index) == 0)"/>
    <!-- Its lockstep thread is the trainer's link thread, not pinned with several simulators. -->
    <param if="$(arg cpu_affinity)" name="worker_cpus" type="yaml" value="$(eval str(list(range(int(first_cpu) + 1, int(first_cpu) + int(sim_threads)))))"/>
  </node>

  <include if="$(eval int(index) + 1 &lt; int(num_sims))" file="$(dirname)/simulators.launch">
    <arg name="index" value="$(eval int(index) + 1)"/>
    <arg name="num_sims" value="$(arg num_sims)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="randomise" value="$(arg randomise)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="num_envs" value="$(arg num_envs)"/>
    <arg name="num_threads" value="$(arg num_threads)"/>
    <arg name="tf_rate" value="$(arg tf_rate)"/>
    <arg name="preset_dir" value="$(arg preset_dir)"/>
    <arg name="nodelet" value="$(arg nodelet)"/>
    <arg name="cpu_affinity" value="$(arg cpu_affinity)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="use_sim_time" value="$(arg use_sim_time)"/>
  </include>
</launch>
