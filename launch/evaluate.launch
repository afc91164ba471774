<!-- Evaluates a saved policy in closed loop: the mean return over `episodes` deterministic
     episodes, published on /ppos_evaluate/ppos_policy/evaluation and logged.
       roslaunch ppos evaluate.launch checkpoint:=PATH task:=HalfCheetah episodes:=10
     With realtime:=true the simulator runs at the model's rate (for watching in RViz).
     The nodes run in the namespace `ns` (default ppos_evaluate), so that an evaluation next to a
     training (/ppos_sim, /ppos_trainer) or a served policy (/ppos_policy) replaces none of them;
     the simulator's tf frames are under it too (ppos_evaluate/env0/<body>), apart from a
     training's. -->
<launch>
  <arg name="checkpoint" doc="the checkpoint to evaluate (required)"/>
  <arg name="task" default="HalfCheetah" doc="the checkpoint's task: a name, or a task file (relative to the launching shell)"/>
  <!-- The checkpoint names a task file by its absolute path; the node runs in $ROS_HOME. -->
  <arg name="task_ref" value="$(eval task if not (task.endswith('.yaml') or task.endswith('.yml') or '/' in task) or task.startswith('/') else optenv('PWD', '.') + '/' + task)"/>
  <arg name="randomise" default="false" doc="a task file's domain randomisation (default: the nominal model)"/>
  <arg name="episodes" default="10" doc="deterministic test episodes of the evaluation"/>
  <arg name="num_envs" default="1" doc="environments of the simulator"/>
  <arg name="seed" default="1000" doc="the simulator's seed: the episodes' initial states"/>
  <arg name="realtime" default="false" doc="run the simulator at the model's rate (for watching in RViz) instead of in lockstep"/>
  <arg name="ns" default="ppos_evaluate" doc="namespace of the simulator, the policy node and their topics, and the simulator's tf prefix (frames NS/env0/BODY)"/>
  <arg name="use_sim_time" default="false" doc="set /use_sim_time: the simulator publishes /clock and stamps in simulated time"/>
  <arg name="output" default="screen" doc="screen or log: where the nodes' output goes"/>
  <!-- Loopback by default (ROS 1 has no authentication; docs/security.md): the nodes advertise
       ROS_HOSTNAME, else ROS_IP, else localhost, and libppos_loopback_bind makes their XML-RPC
       server listen on loopback too when that address is a loopback one. -->
  <env name="ROS_HOSTNAME" value="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', 'localhost')))"/>
  <env name="LD_PRELOAD" value="$(eval optenv('LD_PRELOAD', '') if 'libppos_loopback_bind' in optenv('LD_PRELOAD', '') else (optenv('LD_PRELOAD', '') + ' libppos_loopback_bind.so').strip())"/>
  <!-- false sets it too, so that an earlier launch's true on the same roscore does not survive. -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <group ns="$(arg ns)">
    <node pkg="ppos" type="ppos_sim" name="ppos_sim" output="$(arg output)" required="true" clear_params="true">
      <param name="task" value="$(arg task_ref)"/>
      <param name="randomise" value="$(arg randomise)"/>
      <param name="num_envs" value="$(arg num_envs)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="mode" value="$(eval 'realtime' if realtime else 'lockstep')"/>
    </node>
    <node pkg="ppos" type="ppos_policy" name="ppos_policy" output="$(arg output)" required="true" clear_params="true">
      <param name="checkpoint" value="$(arg checkpoint)"/>
      <param name="evaluate" value="true"/>
      <param name="episodes" value="$(arg episodes)"/>
    </node>
  </group>
</launch>
