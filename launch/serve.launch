<!-- Serves a saved policy:  roslaunch ppos serve.launch checkpoint:=PATH
     then  rosservice call /ppos_policy/get_action "observation: [...]"
     With ns:=NS the node is /NS/ppos_policy (several policies on one master). -->
<launch>
  <arg name="checkpoint" doc="checkpoint written by ppos_trainer"/>
  <arg name="ns" default="/" doc="namespace of the policy node (/: /ppos_policy)"/>
  <arg name="output" default="screen" doc="screen or log: where the node's output goes"/>
  <!-- Loopback by default (ROS 1 has no authentication; docs/security.md): the nodes advertise
       ROS_HOSTNAME, else ROS_IP, else localhost, and libppos_loopback_bind makes their XML-RPC
       server listen on loopback too when that address is a loopback one. -->
  <env name="ROS_HOSTNAME" value="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', 'localhost')))"/>
  <env name="LD_PRELOAD" value="$(eval optenv('LD_PRELOAD', '') if 'libppos_loopback_bind' in optenv('LD_PRELOAD', '') else (optenv('LD_PRELOAD', '') + ' libppos_loopback_bind.so').strip())"/>
  <group ns="$(arg ns)">
    <node pkg="ppos" type="ppos_policy" name="ppos_policy" output="$(arg output)" required="true" clear_params="true">
      <param name="checkpoint" value="$(arg checkpoint)"/>
    </node>
  </group>
</launch>
