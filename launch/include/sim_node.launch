<!-- The node of sim.launch (see there), every name relative, so that sim.launch's include of
     this file in its `namespace` puts the simulator in its training's namespace. sim.launch
     gives every argument (pass_all_args) once it has checked them: not meant to be run alone. -->
<launch>
  <arg name="command"/>
  <arg name="cpu_affinity"/>
  <arg name="first_cpu"/>
  <arg name="index"/>
  <arg name="joint_states"/>
  <arg name="mode"/>
  <arg name="ns"/>
  <arg name="num_envs"/>
  <arg name="num_threads"/>
  <arg name="odom"/>
  <arg name="output"/>
  <arg name="preset_dir"/>
  <arg name="randomise"/>
  <arg name="seed"/>
  <arg name="task_ref"/>
  <arg name="tf_rate"/>
  <arg name="trainer"/>
  <arg name="use_sim_time"/>

  <node pkg="ppos" type="ppos_sim" name="$(arg ns)" output="$(arg output)" required="true" clear_params="true">
    <!-- One of several: its own topics, named after it, which its env_info tells the trainer. -->
    <remap if="$(eval str(index) != '')" from="observations" to="$(arg ns)/observations"/>
    <remap if="$(eval str(index) != '')" from="actions" to="$(arg ns)/actions"/>
    <!-- A robot: its topics, remappable (a real robot's names, the controller's). -->
    <remap if="$(eval mode == 'robot')" from="joint_states" to="$(arg joint_states)"/>
    <remap if="$(eval mode == 'robot')" from="odom" to="$(arg odom)"/>
    <remap if="$(eval mode == 'robot')" from="command" to="$(arg command)"/>
    <param name="task" value="$(arg task_ref)"/>
    <param name="randomise" value="$(arg randomise)"/>
    <param name="num_envs" value="$(eval 1 if mode == 'robot' else num_envs)"/>
    <param name="num_threads" value="$(arg num_threads)"/>
    <param name="seed" value="$(eval seed if str(index) == '' else int(seed) + int(index))"/>
    <rosparam command="load" file="$(arg preset_dir)/sim.yaml"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="tf_rate" value="$(arg tf_rate)"/>
    <param name="trainer" value="$(arg trainer)"/>
    <param name="publish_clock" value="$(eval use_sim_time and str(index) in ('', '0'))"/>
    <param if="$(arg cpu_affinity)" name="lockstep_cpu" value="$(arg first_cpu)"/>
    <param if="$(arg cpu_affinity)" name="worker_cpus" type="yaml" value="$(eval str(list(range(int(first_cpu) + 1, int(first_cpu) + int(num_threads)))))"/>
  </node>
</launch>
