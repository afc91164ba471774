<!-- The nodes of train.launch (see there): the simulator(s), the trainer, the nodelet manager
     and the recorder, every name relative, so that train.launch's include of this file in its
     ns (or a <group ns> around an include of train.launch) puts the whole training in one
     namespace.
     train.launch gives every argument (pass_all_args) once it has checked them: not meant to
     be run alone. -->
<launch>
  <arg name="alpha"/>
  <arg name="background_evaluation"/>
  <arg name="bag"/>
  <arg name="checkpoint"/>
  <arg name="checkpoint_every"/>
  <arg name="config"/>
  <arg name="cpu_affinity"/>
  <arg name="episode_bag"/>
  <arg name="epochs"/>
  <arg name="local_sim"/>
  <arg name="method"/>
  <arg name="nodelet"/>
  <arg name="num_envs"/>
  <arg name="num_sims"/>
  <arg name="num_threads"/>
  <arg name="output"/>
  <arg name="overwrite"/>
  <arg name="preset_dir"/>
  <arg name="randomise"/>
  <arg name="randomise_tests"/>
  <arg name="record_bag"/>
  <arg name="record_every"/>
  <arg name="record_topics"/>
  <arg name="resume"/>
  <arg name="seed"/>
  <arg name="shutdown_when_done"/>
  <arg name="sims"/>
  <arg name="task_config"/>
  <arg name="task_ref"/>
  <arg name="test_episodes"/>
  <arg name="tf_rate"/>
  <arg name="total_steps"/>
  <arg name="use_sim_time"/>

  <param if="$(eval local_sim and num_sims == 1)" name="ppos_sim/trainer" value="$(eval 'ppos_manager' if nodelet else '')"/>  <!-- whose actions the simulator takes: nodelets publish as their manager; empty: the first to answer (set in both modes, so that no earlier launch's value stays; local_sim:=false: sim.launch's trainer argument) -->
  <group unless="$(arg nodelet)">
    <node if="$(eval local_sim and num_sims == 1)" pkg="ppos" type="ppos_sim" name="ppos_sim" output="$(arg output)" required="true" clear_params="true">
      <param name="task" value="$(arg task_ref)"/>
      <param name="randomise" value="$(arg randomise)"/>
      <param name="num_envs" value="$(arg num_envs)"/>
      <param name="num_threads" value="$(arg num_threads)"/>
      <param name="seed" value="$(arg seed)"/>
      <rosparam command="load" file="$(arg preset_dir)/sim.yaml"/>
      <param name="mode" value="lockstep"/>
      <param name="tf_rate" value="$(arg tf_rate)"/>
      <param name="publish_clock" value="$(arg use_sim_time)"/>  <!-- as sim.launch sets it -->
      <param if="$(arg cpu_affinity)" name="lockstep_cpu" value="0"/>
      <param if="$(arg cpu_affinity)" name="worker_cpus" type="yaml" value="$(eval str(list(range(1, int(num_threads)))))"/>
    </node>
    <node pkg="ppos" type="ppos_trainer" name="ppos_trainer" output="$(arg output)" required="true" clear_params="true">
      <rosparam unless="$(arg resume)" command="load" file="$(arg preset_dir)/base.yaml"/>
      <rosparam if="$(eval task_config not in ('', 'none') and not resume)" command="load" file="$(arg task_config)"/>
      <rosparam if="$(eval config != '' and not resume)" command="load" file="$(arg config)"/>
      <!-- One simulator: its network thread beside the simulator's; several: not pinned, as
           that thread answers all of them. -->
      <param if="$(eval cpu_affinity and int(num_sims) == 1)" name="lockstep_cpu" value="0"/>
      <param name="method" value="$(arg method)"/>
      <param name="seed" value="$(arg seed)"/>
      <param if="$(eval total_steps != '')" name="total_steps" value="$(arg total_steps)"/>
      <param name="alpha" type="str" value="$(arg alpha)"/>
      <param name="checkpoint" value="$(arg checkpoint)"/>
      <param name="checkpoint_every" value="$(arg checkpoint_every)"/>
      <param name="resume" value="$(arg resume)"/>
      <param if="$(eval epochs != '')" name="epochs" value="$(arg epochs)"/>
      <param if="$(eval test_episodes != '')" name="test_episodes" value="$(arg test_episodes)"/>
      <param name="background_evaluation" value="$(arg background_evaluation)"/>
      <param name="overwrite" value="$(arg overwrite)"/>
      <param name="bag" value="$(arg bag)"/>
      <param name="episode_bag" value="$(arg episode_bag)"/>
      <param name="record_every" value="$(arg record_every)"/>
      <param name="shutdown_when_done" value="$(arg shutdown_when_done)"/>
      <param name="randomise_tests" value="$(arg randomise_tests)"/>
      <param if="$(eval num_sims > 1)" name="sims" type="yaml" value="$(arg sims)"/>
    </node>
  </group>

  <group if="$(arg nodelet)">
    <node pkg="nodelet" type="nodelet" name="ppos_manager" args="manager" output="$(arg output)" required="true" clear_params="true">
      <param name="num_worker_threads" value="4"/>
    </node>
    <node if="$(eval local_sim and num_sims == 1)" pkg="nodelet" type="nodelet" name="ppos_sim" args="load ppos/SimNodelet ppos_manager" output="$(arg output)" required="true" clear_params="true">
      <param name="task" value="$(arg task_ref)"/>
      <param name="randomise" value="$(arg randomise)"/>
      <param name="num_envs" value="$(arg num_envs)"/>
      <param name="num_threads" value="$(arg num_threads)"/>
      <param name="seed" value="$(arg seed)"/>
      <rosparam command="load" file="$(arg preset_dir)/sim.yaml"/>
      <param name="mode" value="lockstep"/>
      <param name="tf_rate" value="$(arg tf_rate)"/>
      <param name="publish_clock" value="$(arg use_sim_time)"/>  <!-- as sim.launch sets it -->
      <!-- Its lockstep thread is the trainer's (the trainer's lockstep_cpu pins it). -->
      <param if="$(arg cpu_affinity)" name="worker_cpus" type="yaml" value="$(eval str(list(range(1, int(num_threads)))))"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="ppos_trainer" args="load ppos/TrainerNodelet ppos_manager" output="$(arg output)" required="true" clear_params="true">
      <rosparam unless="$(arg resume)" command="load" file="$(arg preset_dir)/base.yaml"/>
      <rosparam if="$(eval task_config not in ('', 'none') and not resume)" command="load" file="$(arg task_config)"/>
      <rosparam if="$(eval config != '' and not resume)" command="load" file="$(arg config)"/>
      <!-- One simulator nodelet: the link's thread, which also steps it; several: not pinned. -->
      <param if="$(eval cpu_affinity and int(num_sims) == 1 and local_sim)" name="lockstep_cpu" value="0"/>
      <param name="method" value="$(arg method)"/>
      <param name="seed" value="$(arg seed)"/>
      <param if="$(eval total_steps != '')" name="total_steps" value="$(arg total_steps)"/>
      <param name="alpha" type="str" value="$(arg alpha)"/>
      <param name="checkpoint" value="$(arg checkpoint)"/>
      <param name="checkpoint_every" value="$(arg checkpoint_every)"/>
      <param name="resume" value="$(arg resume)"/>
      <param if="$(eval epochs != '')" name="epochs" value="$(arg epochs)"/>
      <param if="$(eval test_episodes != '')" name="test_episodes" value="$(arg test_episodes)"/>
      <param name="background_evaluation" value="$(arg background_evaluation)"/>
      <param name="overwrite" value="$(arg overwrite)"/>
      <param name="bag" value="$(arg bag)"/>
      <param name="episode_bag" value="$(arg episode_bag)"/>
      <param name="record_every" value="$(arg record_every)"/>
      <param name="shutdown_when_done" value="$(arg shutdown_when_done)"/>
      <param name="randomise_tests" value="$(arg randomise_tests)"/>
      <param if="$(eval num_sims > 1)" name="sims" type="yaml" value="$(arg sims)"/>
    </node>
  </group>

  <!-- Simulators 0..K-1 of num_sims:=K > 1 (one recursive include, roslaunch having no loop). -->
  <include if="$(eval local_sim and num_sims > 1)" file="$(dirname)/simulators.launch">
    <arg name="index" value="0"/>
    <arg name="num_sims" value="$(arg num_sims)"/>
    <arg name="task" value="$(arg task_ref)"/>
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

  <!-- Topics of the user's own, recorded beside the run (the run's bag is the trainer's own:
       every message of the run is in it, the last evaluation included). Uncompressed chunks of
       4 KB, as the run bag's: a launch killed with SIGKILL keeps all but the last chunk. -->
  <node if="$(eval record_topics != '')" pkg="rosbag" type="record" name="ppos_record" output="log"
        args="--chunksize=4 -O $(arg record_bag) $(arg record_topics)"/>
</launch>
