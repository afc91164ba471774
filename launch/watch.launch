<!-- Watch a trained policy walk in RViz at real speed: the simulator in realtime mode with one
     environment, the policy node answering its observations from the checkpoint, and RViz on
     rviz/ppos_watch.rviz (the robot's markers, a camera following ppos_watch/env0/torso).
     Everything is in the namespace `ns`, and so are the simulator's tf frames (its tf prefix
     is its namespace: ppos_watch/env0/<body>), so that a watch beside a training on the same
     master replaces none of its nodes and broadcasts none of its frames (env0/<body>).
       roslaunch ppos watch.launch checkpoint:=$HOME/.ros/ppos_HalfCheetah_ppos_0.ckpt task:=HalfCheetah -->
<launch>
  <arg name="checkpoint" doc="checkpoint written by ppos_trainer"/>
  <arg name="task" default="HalfCheetah" doc="the checkpoint's task"/>
  <!-- The checkpoint names a task file by its absolute path; the node runs in $ROS_HOME. -->
  <arg name="task_ref" value="$(eval task if not (task.endswith('.yaml') or task.endswith('.yml') or '/' in task) or task.startswith('/') else optenv('PWD', '.') + '/' + task)"/>
  <arg name="randomise" default="false" doc="a task file's domain randomisation (default: the nominal model)"/>
  <arg name="seed" default="1000" doc="the simulator's seed: the episodes' initial states"/>
  <arg name="episodes" default="1000000" doc="episodes to play before stopping"/>
  <arg name="realtime_factor" default="1.0" doc="simulated seconds per wall-clock second"/>
  <arg name="rviz" default="true" doc="start RViz"/>
  <arg name="output" default="screen" doc="screen or log: where the nodes' output goes"/>
  <arg name="ns" default="ppos_watch" doc="namespace of the simulator, the policy node and RViz (names never collide with a training's), and the simulator's tf prefix (frames NS/env0/BODY)"/>
  <arg name="rviz_config" default="$(find ppos)/rviz/ppos_watch.rviz" doc="its camera follows ppos_watch/env0/torso: with another ns, a copy following NS/env0/torso"/>
  <arg name="use_sim_time" default="false" doc="set /use_sim_time: the simulator publishes /clock, and RViz and the stamps follow simulated time"/>
  <!-- Loopback by default (ROS 1 has no authentication; docs/security.md): the nodes advertise
       ROS_HOSTNAME, else ROS_IP, else localhost, and libppos_loopback_bind makes their XML-RPC
       server listen on loopback too when that address is a loopback one. -->
  <env name="ROS_HOSTNAME" value="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', 'localhost')))"/>
  <env name="LD_PRELOAD" value="$(eval optenv('LD_PRELOAD', '') if 'libppos_loopback_bind' in optenv('LD_PRELOAD', '') else (optenv('LD_PRELOAD', '') + ' libppos_loopback_bind.so').strip())"/>
  <!-- false sets it too, so that an earlier launch's true on the same roscore does not survive. -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <group ns="$(arg ns)">
  <node pkg="ppos" type="ppos_sim" name="ppos_sim" output="$(arg output)" clear_params="true">
    <param name="task" value="$(arg task_ref)"/>
    <param name="randomise" value="$(arg randomise)"/>
    <param name="num_envs" value="1"/>
    <param name="num_threads" value="1"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="mode" value="realtime"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <!-- every step on tf, so that RViz moves smoothly -->
    <param name="tf_rate" value="1000.0"/>
    <rosparam param="visual_envs">[0]</rosparam>
  </node>
  <node pkg="ppos" type="ppos_policy" name="ppos_policy" output="$(arg output)" required="true" clear_params="true">
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="evaluate" value="true"/>
    <param name="episodes" value="$(arg episodes)"/>
  </node>
  <!-- rviz/ppos_watch.rviz (as rviz/ppos.rviz) names the training's /ppos_sim/robot_markers. -->
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)">
    <remap from="/ppos_sim/robot_markers" to="ppos_sim/robot_markers"/>
  </node>
  </group>
</launch>
