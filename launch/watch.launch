<!-- Watch a trained policy walk in RViz at real speed: the simulator in realtime mode with one
     environment, the policy node answering its observations from the checkpoint, and RViz on
     rviz/ppos.rviz (the robot's markers, a camera following env0/torso).
       roslaunch ppos watch.launch checkpoint:=$HOME/.ros/ppos_HalfCheetah_ppos_0.ckpt task:=HalfCheetah -->
<launch>
  <arg name="checkpoint" doc="checkpoint written by ppos_trainer"/>
  <arg name="task" default="HalfCheetah" doc="the checkpoint's task"/>
  <arg name="seed" default="1000"/>
  <arg name="episodes" default="1000000" doc="episodes to play before stopping"/>
  <arg name="realtime_factor" default="1.0" doc="simulated seconds per wall-clock second"/>
  <arg name="rviz" default="true" doc="start RViz"/>
  <arg name="rviz_config" default="$(find ppos)/rviz/ppos.rviz"/>
  <arg name="output" default="screen"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <node pkg="ppos" type="ppos_sim" name="ppos_sim" output="$(arg output)">
    <param name="task" value="$(arg task)"/>
    <param name="num_envs" value="1"/>
    <param name="num_threads" value="1"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="mode" value="realtime"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <!-- every step on tf, so that RViz moves smoothly -->
    <param name="tf_rate" value="1000.0"/>
    <rosparam param="visual_envs">[0]</rosparam>
  </node>
  <node pkg="ppos" type="ppos_policy" name="ppos_policy" output="$(arg output)" required="true">
    <param name="checkpoint" value="$(arg checkpoint)"/>
    <param name="evaluate" value="true"/>
    <param name="episodes" value="$(arg episodes)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
