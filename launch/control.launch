<!-- The policy of a checkpoint driving a robot through the robot's own topics (ppos_policy's
     controller mode): it reads sensor_msgs/JointState (and nav_msgs/Odometry where the task
     has a floating base), builds the task's observation by the model's joint names, and
     publishes std_msgs/Float64MultiArray commands (a ros_control joint-group controller's
     command type) at the task's control rate, under a watchdog. It starts disabled:
       roslaunch ppos control.launch checkpoint:=PATH joint_states:=/joint_states \
         command:=/effort_controller/command
       rosservice call /ppos_policy/enable "data: true"
     Against ppos_sim's robot mode (the whole path on this machine):
       roslaunch ppos sim.launch mode:=robot task:=CartPoleSwingUp randomise:=false
     docs/interfaces.md, "Controller mode", has the topics, parameters and the watchdog. -->
<launch>
  <arg name="checkpoint" doc="checkpoint written by ppos_train or ppos_trainer"/>
  <arg name="task" default="" doc="the task whose observation is built: a name or a task file (relative to the launching shell); empty: the checkpoint's"/>
  <!-- The node runs in $ROS_HOME: a relative task file path is made absolute here. -->
  <arg name="task_ref" value="$(eval task if not (task.endswith('.yaml') or task.endswith('.yml') or '/' in task) or task.startswith('/') else optenv('PWD', '.') + '/' + task)" doc="(computed) the task as the node reads it: a relative task file made absolute"/>
  <arg name="joint_states" default="joint_states" doc="the robot's sensor_msgs/JointState topic"/>
  <arg name="odom" default="odom" doc="the robot's nav_msgs/Odometry topic (read only when the observation needs a floating base)"/>
  <arg name="command" default="command" doc="the std_msgs/Float64MultiArray topic of the commands (a joint-group controller's command)"/>
  <arg name="rate" default="" doc="commands per second; empty: the task's control rate, 1 / (timestep x frame_skip)"/>
  <arg name="state_timeout" default="" doc="seconds after which the newest state is stale; empty: three control periods"/>
  <arg name="safe_command" default="zero" doc="what a stale or non-finite state holds: zero, or last (the policy's last command)"/>
  <arg name="enabled" default="false" doc="send commands from the start (else after ~enable)"/>
  <arg name="wait_for_checkpoint" default="0" doc="seconds to wait for the checkpoint to appear"/>
  <arg name="ns" default="/" doc="namespace of the policy node (/: /ppos_policy)"/>
  <arg name="output" default="screen" doc="screen or log: where the nodes' output goes"/>
  <!-- Loopback by default (ROS 1 has no authentication; docs/security.md), as serve.launch. -->
  <env name="ROS_HOSTNAME" value="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', 'localhost')))"/>
  <env name="LD_PRELOAD" value="$(eval optenv('LD_PRELOAD', '') if 'libppos_loopback_bind' in optenv('LD_PRELOAD', '') else (optenv('LD_PRELOAD', '') + ' libppos_loopback_bind.so').strip())"/>
  <group ns="$(arg ns)">
    <node pkg="ppos" type="ppos_policy" name="ppos_policy" output="$(arg output)" required="true" clear_params="true">
      <remap from="joint_states" to="$(arg joint_states)"/>
      <remap from="odom" to="$(arg odom)"/>
      <remap from="command" to="$(arg command)"/>
      <param name="checkpoint" value="$(arg checkpoint)"/>
      <param name="wait_for_checkpoint" value="$(arg wait_for_checkpoint)"/>
      <param name="controller" value="true"/>
      <param if="$(eval task != '')" name="task" value="$(arg task_ref)"/>
      <param if="$(eval str(rate) != '')" name="rate" value="$(arg rate)"/>
      <param if="$(eval str(state_timeout) != '')" name="state_timeout" value="$(arg state_timeout)"/>
      <param name="safe_command" value="$(arg safe_command)"/>
      <param name="enabled" value="$(arg enabled)"/>
    </node>
  </group>
</launch>
