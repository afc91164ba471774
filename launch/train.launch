<!-- Online training: the simulator and the trainer, optionally in one nodelet manager, and a
     bag of the run, which the trainer writes itself (the same bag as ppos_train's). At the
     end of the budget the trainer completes its bag and checkpoint and tells the simulators
     that the run is over: they end, the trainer ends, and so does the launch (exit status 0).
       roslaunch ppos train.launch task:=HalfCheetah method:=ppos seed:=0 total_steps:=250000 alpha:=auto bag:=/tmp/run.bag
     A node that fails still ends the launch, with its error in the output (the simulator and
     the trainer are required). Every node clears its private parameters first (clear_params): nothing set by an earlier
     launch on the same roscore survives. Bad num_envs / num_threads end the launch before
     anything starts (exit status 1); a simulator or trainer that fails at start ends it too
     (both are required), with the node's error in the output.
     local_sim:=false starts no simulator: one started by sim.launch, on this host or another
     against this launch's master, takes its place (docs/scaling.md).
     num_sims:=K (K > 1) starts K simulators ppos_sim_0..ppos_sim_K-1 instead of ppos_sim, each
     of num_envs environments, seed + k and its own topics ppos_sim_k/observations and
     ppos_sim_k/actions (launch/include/simulators.launch), and gives the trainer their list
     (~sims); with local_sim:=false none of them is started here (sim.launch index:=k).
     ns:=NS puts the whole training (simulators, trainer, nodelet manager, recorder) in the
     namespace NS: /NS/ppos_sim, /NS/ppos_trainer, their topics and services, tf frames
     NS/env0/<body> and, in the episode bag, NS/eval/<body>; several trainings then share one
     master (an <include> of this file in <group ns="NS"> does the same). use_sim_time:=true
     sets /use_sim_time: the simulator publishes /clock and every stamp is simulated time. -->
<launch>
  <arg name="task" default="HalfCheetah" doc="HalfCheetah, Ant, Humanoid, Swimmer, Reacher, Hopper, Walker2d, InvertedPendulum; a task file (path/to/robot.yaml, relative to the launching shell's directory), or the name of one in $PPOS_TASK_PATH or the package's tasks/ (CartPoleSwingUp)"/>
  <!-- The nodes run in $ROS_HOME: a relative task file path is made absolute here; its stem names
       the checkpoint and config/STEM.yaml. -->
  <arg name="task_is_file" value="$(eval task.endswith('.yaml') or task.endswith('.yml') or '/' in task)"/>
  <arg name="task_ref" value="$(eval task if not task_is_file or task.startswith('/') else optenv('PWD', '.') + '/' + task)"/>
  <arg name="task_stem" value="$(eval task.split('/')[-1].rsplit('.', 1)[0] if task_is_file else task)"/>
  <arg name="randomise" default="true" doc="a task file's domain randomisation in the training environments"/>
  <arg name="randomise_tests" default="false" doc="also in the trainer's test environments (default: the nominal model)"/>
  <arg name="method" default="ppos" doc="ppo, pporb or ppos"/>
  <arg name="seed" default="0" doc="the run's seed: networks, sampling and the simulator's environments (simulator k: seed + k)"/>
  <arg name="total_steps" default="" doc="the budget, in the config's budget_unit (default preset: environment steps; paper: gradient steps); empty: the config's (250000; 1000000 for Humanoid, and with the default preset Hopper, Walker2d), or on resume:=true the checkpoint's"/>
  <arg name="alpha" default="default" doc="default (alpha_ppos / alpha_pporb of the config; on resume the checkpoint's), auto (alpha(|O|) rule) or a number"/>
  <arg name="num_envs" default="8" doc="environments per simulator (the trainer's rollout width)"/>
  <arg name="num_threads" default="2" doc="threads stepping the environments; with num_sims:=K > 1 shared out among the K simulators (num_threads / K each, at least 1)"/>
  <arg name="preset" default="default" doc="default: config/base.yaml + config/TASK.yaml (recommended); paper: config/paper/base.yaml + config/paper/TASK.yaml (the paper's protocol: gradient-step budget, 10-episode rollouts)"/>
  <arg name="config" default="" doc="a YAML file of your own, loaded after the preset's two (its keys win); not read on resume"/>
  <arg name="ns" default="" doc="namespace of the whole training (empty: the launch's own, the root one unless included in a group): its nodes, topics, services and tf frames (NS/env0/...)"/>
  <arg name="use_sim_time" default="false" doc="set /use_sim_time: the simulator publishes /clock (simulator 0 of several), and stamps are simulated time"/>
  <arg name="checkpoint" default="$(eval optenv('ROS_HOME', env('HOME') + '/.ros') + '/ppos_%s_%s_%s%s%s' % (task_stem, method, seed, '' if preset == 'default' else '_' + preset, '' if alpha == 'default' or method == 'ppo' else '_a' + str(alpha)) + ('' if str(ns) == '' else '_' + str(ns).strip('/').replace('/', '_')) + '.ckpt')" doc="$ROS_HOME (~/.ros)/ppos_TASK_METHOD_SEED[_PRESET][_aALPHA][_NS].ckpt"/>
  <arg name="overwrite" default="false" doc="start afresh even though the checkpoint exists (replacing it); without it or resume:=true an existing checkpoint ends the launch"/>
  <arg name="checkpoint_every" default="10" doc="updates between checkpoints"/>
  <arg name="resume" default="false" doc="continue from the checkpoint: its configuration and budget (unless total_steps is given); method, seed and alpha must match it"/>
  <arg name="bag" default="" doc="the run's bag (run_info, episodes, updates, evaluations), written by the trainer (empty: no bag)"/>
  <arg name="record_topics" default="" doc="topics of your own to record with rosbag record, space separated (empty: no recorder)"/>
  <arg name="record_bag" default="$(eval (bag[:-4] if bag.endswith('.bag') else bag) + '_topics.bag' if bag != '' else 'ppos_topics.bag')" doc="the bag of record_topics (default: BAG_topics.bag; a relative path is in ROS_HOME)"/>
  <!-- Empty unless given, like test_episodes: an epochs key of config:=FILE then holds, as it
       does for ppos_train's config file. -->
  <arg name="epochs" default="" doc="evaluations over the budget; empty: the config's, else 100 (the paper's epochs)"/>
  <arg name="test_episodes" default="" doc="test episodes per evaluation; empty: the preset's (default: 1; paper: 100, played by the policy's samples)"/>
  <arg name="background_evaluation" default="false" doc="evaluations on a thread of their own, at nice 19, beside the training: the same numbers, in less time only where a core is idle (not on 2 cores, where the simulator's and the updates' threads use both: docs/benchmarks.md)"/>
  <arg name="record_episodes" default="false" doc="also write test episodes step by step (observations, actions, rewards, tf) to BAG_episodes.bag"/>
  <arg name="record_every" default="10" doc="evaluations between recorded test episodes"/>
  <arg name="episode_bag" default="$(eval (bag[:-4] if bag.endswith('.bag') else bag) + '_episodes.bag' if record_episodes and bag != '' else '')" doc="the bag of recorded test episodes (default: BAG_episodes.bag with record_episodes:=true and a bag, else none)"/>
  <arg name="num_sims" default="1" doc="simulators feeding the trainer, each of num_envs environments; 1: ppos_sim on /observations and /actions; K > 1: ppos_sim_0..ppos_sim_K-1, seeds seed + k, topics ppos_sim_k/observations and ppos_sim_k/actions"/>
  <arg name="local_sim" default="true" doc="start the simulator here; false: the trainer only, for a simulator started by sim.launch, possibly on another host"/>
  <arg name="nodelet" default="false" doc="run both nodes in one nodelet manager (the whole lockstep on one thread: the main job's setting, faster on few cores)"/>
  <arg name="cpu_affinity" default="false" doc="pin the lockstep threads to CPU 0 (over TCPROS both nodes'; nodelet:=true the trainer's, which also steps the simulator) and the simulator's workers to CPUs 1..num_threads-1 (for a machine given to the run); num_sims:=K > 1: simulator k's threads to CPUs from k x num_threads / K on (nodelet:=true its workers), the trainer not pinned"/>
  <arg name="tf_rate" default="20.0" doc="body poses on /tf per simulated second, of the simulator's first tf_envs environments (default 1; 0: none)"/>
  <arg name="shutdown_when_done" default="true" doc="stop the trainer (and the launch) at the end of the budget"/>
  <arg name="output" default="screen" doc="screen or log: where the nodes' output goes"/>

  <!-- The preset's files; the task file holds only what differs from the base. -->
  <arg name="preset_dir" value="$(eval find('ppos') + '/config' + ('' if preset == 'default' else '/' + preset))"/>
  <arg name="task_config" default="$(eval preset_dir + '/' + task_stem + '.yaml')" doc="the trainer's settings of the task, loaded after the preset's base.yaml: config/TASK.yaml (a task file: config/STEM.yaml); none: no such file (a task file of your own without one)"/>
  <!-- Arguments the simulator would refuse end the launch here, with exit status 1 (roslaunch
       exits 0 when a required node dies, so a node cannot give the launch a failing status). -->
  <arg name="check_num_envs" value="$(eval 1 if str(num_envs).isdigit() and int(num_envs) > 0 else int('train.launch: num_envs:=%s must be a positive integer' % num_envs))"/>
  <arg name="check_num_threads" value="$(eval 1 if str(num_threads).isdigit() and int(num_threads) > 0 else int('train.launch: num_threads:=%s must be a positive integer' % num_threads))"/>
  <arg name="check_num_sims" value="$(eval 1 if str(num_sims).isdigit() and int(num_sims) > 0 else int('train.launch: num_sims:=%s must be a positive integer' % num_sims))"/>
  <!-- The trainer's ~sims with num_sims:=K > 1, a YAML list: [ppos_sim_0, ..., ppos_sim_K-1]. -->
  <arg name="sims" value="$(eval '[' + ', '.join('ppos_sim_%d' % k for k in range(int(num_sims))) + ']')"/>
  <arg name="check_total_steps" value="$(eval 1 if total_steps == '' or str(total_steps).isdigit() and int(total_steps) > 0 else int('train.launch: total_steps:=%s must be a positive integer (or empty: the config\'s)' % total_steps))"/>

  <!-- Loopback by default (ROS 1 has no authentication; docs/security.md): the nodes advertise
       ROS_HOSTNAME, else ROS_IP, else localhost, and libppos_loopback_bind makes their XML-RPC
       server listen on loopback too when that address is a loopback one. -->
  <env name="ROS_HOSTNAME" value="$(eval optenv('ROS_HOSTNAME', optenv('ROS_IP', 'localhost')))"/>
  <env name="LD_PRELOAD" value="$(eval optenv('LD_PRELOAD', '') if 'libppos_loopback_bind' in optenv('LD_PRELOAD', '') else (optenv('LD_PRELOAD', '') + ' libppos_loopback_bind.so').strip())"/>

  <!-- Like every launch file of the package: false sets it too, so that an earlier launch's true
       on the same roscore does not survive. -->
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <!-- The nodes, in `ns` (roslaunch refuses an empty ns attribute: without one, they are in the
       launch's own namespace). -->
  <include if="$(eval str(ns) != '')" ns="$(arg ns)" file="$(dirname)/include/train_nodes.launch" pass_all_args="true"/>
  <include unless="$(eval str(ns) != '')" file="$(dirname)/include/train_nodes.launch" pass_all_args="true"/>
</launch>
