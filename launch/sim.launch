<!-- One simulator (ppos_sim) for a trainer that runs elsewhere: on another host, against that
     host's master (docs/scaling.md), or on this one. It starts no trainer and no master
     of its own when ROS_MASTER_URI names a running one.
       host A:  roslaunch ppos train.launch local_sim:=false task:=HalfCheetah seed:=0 ...
       host B:  ROS_MASTER_URI=http://A:11311 ROS_IP=B roslaunch ppos sim.launch task:=HalfCheetah seed:=0
     Simulator k of a training with num_sims:=K (K > 1): index:=k, on any host. It is then
     ppos_sim_k, with topics ppos_sim_k/observations and ppos_sim_k/actions and the seed
     stream seed + k, as train.launch num_sims:=K names its own (the trainer's `sims` list).
       host A:  roslaunch ppos train.launch local_sim:=false num_sims:=2 seed:=0 ...
       host B:  ... roslaunch ppos sim.launch index:=0 seed:=0     host C:  ... index:=1 seed:=0
     The arguments are those that train.launch gives its own simulator, with the same names and
     defaults; give the same task and seed as the trainer's launch (a trainer refuses a
     simulator of another task). Bad num_envs / num_threads end the launch before anything
     starts (exit status 1). The node clears its private parameters first (clear_params).
     With mode:=robot it is a robot instead, for ppos_policy's controller mode (control.launch):
     one environment stepped in real time, publishing joint_states (and odom for a model with
     a free joint), taking Float64MultiArray commands on `command`, its episodes' returns on
     ~episodes (docs/interfaces.md, "Controller mode"):
       roslaunch ppos sim.launch mode:=robot task:=CartPoleSwingUp randomise:=false
     The simulator of a training in a namespace (train.launch ns:=NS local_sim:=false) is
     started in that namespace: roslaunch ppos sim.launch namespace:=NS (or an include of this
     file in <group ns="NS">); its tf frames are then NS/env0/<body>. -->
<launch>
  <arg name="task" default="HalfCheetah" doc="HalfCheetah, Ant, Humanoid, Swimmer, Reacher, Hopper, Walker2d, InvertedPendulum; a task file (path/to/robot.yaml, relative to the launching shell's directory), or the name of one in $PPOS_TASK_PATH or the package's tasks/"/>
  <!-- The node runs in $ROS_HOME: a relative task file path is made absolute here. -->
  <arg name="task_ref" value="$(eval task if not (task.endswith('.yaml') or task.endswith('.yml') or '/' in task) or task.startswith('/') else optenv('PWD', '.') + '/' + task)"/>
  <arg name="randomise" default="true" doc="a task file's domain randomisation in the environments"/>
  <arg name="seed" default="0" doc="the environments' seed stream; the trainer's seed for the run train.launch would make"/>
  <arg name="num_envs" default="8" doc="mode:=robot: always 1"/>
  <arg name="num_threads" default="2" doc="threads stepping the environments"/>
  <arg name="index" default="" doc="empty: the one simulator of a training (ppos_sim, topics /observations and /actions); k: simulator k of several (ppos_sim_k, topics ppos_sim_k/observations and ppos_sim_k/actions, seed + k)"/>
  <arg name="check_index" value="$(eval 1 if str(index) == '' or str(index).isdigit() else int('sim.launch: index:=%s must be empty or an integer >= 0' % index))"/>
  <arg name="ns" default="$(eval 'ppos_sim' if str(index) == '' else 'ppos_sim_%s' % index)" doc="the simulator's name, under which its services (env_info, reset) are: what the trainer's `sim` parameter (or an entry of its `sims` list) names (train.launch: ppos_sim; with index:=k, ppos_sim_k)"/>
  <arg name="namespace" default="" doc="the namespace of the simulator: its training's (train.launch ns:=NS local_sim:=false); empty: the launch's own"/>
  <arg name="trainer" default="" doc="the caller id whose actions the simulator takes (a trainer in a nodelet manager publishes as its manager: ppos_manager); empty: the first trainer to answer"/>
  <arg name="cpu_affinity" default="false" doc="pin the lockstep thread to CPU first_cpu and the workers to CPUs first_cpu+1..first_cpu+num_threads-1 (for a machine given to the simulator)"/>
  <arg name="first_cpu" default="0" doc="with cpu_affinity: the lockstep thread's CPU (train.launch num_sims:=K gives simulator k its own CPUs)"/>
  <arg name="tf_rate" default="20.0" doc="body poses on /tf per simulated second, of the simulator's first tf_envs environments (default 1; 0: none)"/>
  <arg name="preset" default="default" doc="the training's preset: its sim.yaml (default: actions clamped into the control ranges; paper: Gym -v2's raw actions and zero contact forces)"/>
  <arg name="preset_dir" default="$(eval find('ppos') + '/config' + ('' if preset == 'default' else '/' + preset))" doc="the directory of the preset's sim.yaml (default: config/ or config/paper/ by preset)"/>
  <arg name="mode" default="lockstep" doc="lockstep (for a trainer) or robot (a robot's topics, in real time)"/>
  <arg name="check_mode" value="$(eval 1 if mode in ('lockstep', 'robot') else int('sim.launch: mode:=%s must be lockstep or robot' % mode))"/>
  <arg name="joint_states" default="joint_states" doc="mode:=robot: the sensor_msgs/JointState topic it publishes"/>
  <arg name="odom" default="odom" doc="mode:=robot: the nav_msgs/Odometry topic of a floating base"/>
  <arg name="command" default="command" doc="mode:=robot: the std_msgs/Float64MultiArray topic of the commands it takes"/>
  <arg name="output" default="screen" doc="screen or log: where the node's output goes"/>
  <arg name="use_sim_time" default="false" doc="set /use_sim_time: the simulator publishes /clock (with index:=k, simulator 0 only: one clock per system) and stamps its messages and tf in simulated time"/>
  <arg name="address" default="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', 'localhost')))" doc="the address the node advertises (its ROS_HOSTNAME): by default the launching shell's ROS_HOSTNAME, else ROS_IP, else localhost; machines.launch gives the remote host's own"/>

  <arg name="check_num_envs" value="$(eval 1 if str(num_envs).isdigit() and int(num_envs) > 0 else int('sim.launch: num_envs:=%s must be a positive integer' % num_envs))"/>
  <arg name="check_num_threads" value="$(eval 1 if str(num_threads).isdigit() and int(num_threads) > 0 else int('sim.launch: num_threads:=%s must be a positive integer' % num_threads))"/>

  <!-- As in train.launch: the node advertises ROS_HOSTNAME, else ROS_IP, else localhost, and
       libppos_loopback_bind keeps its XML-RPC server on loopback only when that address is a
       loopback one. With a real ROS_IP (the multi-host case) nothing is rewritten. (An argument,
       not optenv alone: a launch that starts this on another machine evaluates optenv on its
       own host, whose address the remote node must not advertise.) -->
  <env name="ROS_HOSTNAME" value="$(arg address)"/>
  <env name="LD_PRELOAD" value="$(eval optenv('LD_PRELOAD', '') if 'libppos_loopback_bind' in optenv('LD_PRELOAD', '') else (optenv('LD_PRELOAD', '') + ' libppos_loopback_bind.so').strip())"/>

  <!-- false sets it too, so that an earlier launch's true on the same roscore does not survive. -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <!-- The node, in `namespace` (roslaunch refuses an empty ns attribute). -->
  <include if="$(eval str(namespace) != '')" ns="$(arg namespace)" file="$(dirname)/include/sim_node.launch" pass_all_args="true"/>
  <include unless="$(eval str(namespace) != '')" file="$(dirname)/include/sim_node.launch" pass_all_args="true"/>
</launch>
