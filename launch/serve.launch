<!-- Serves a saved policy:  roslaunch ppos serve.launch checkpoint:=PATH
     then  rosservice call /ppos_policy/get_action "observation: [...]" -->
<launch>
  <arg name="checkpoint" doc="checkpoint written by ppos_trainer"/>
  <arg name="output" default="screen"/>
  <env name="ROS_HOSTNAME" value="$(optenv ROS_HOSTNAME localhost)"/>
  <node pkg="ppos" type="ppos_policy" name="ppos_policy" output="$(arg output)" required="true" clear_params="true">
    <param name="checkpoint" value="$(arg checkpoint)"/>
  </node>
</launch>
