<!-- EXAMPLE, to copy and adapt: not run by the tests (they only parse it: no second host here).
     A training whose simulator runs on another host, started from this one with roslaunch's
     <machine> support (ssh): the master (roslaunch starts it when none runs) and the trainer
     (which writes the bag) here, the simulator on SIM_HOST (docs/scaling.md).
       export ROS_MASTER_URI=http://THIS_HOST_ADDRESS:11311 ROS_IP=THIS_HOST_ADDRESS
       roslaunch ppos machines.launch sim_host:=10.0.0.12 sim_env_loader:=/home/me/ppos_env.sh task:=HalfCheetah bag:=/tmp/run.bag
     What SIM_HOST needs:
       - ppos built (or installed) at the same version, and an ssh server that this host's user
         reaches without a password prompt (key in ~/.ssh/authorized_keys there, SIM_HOST in
         ~/.ssh/known_hosts here: roslaunch (paramiko, python3-paramiko) refuses unknown host
         keys);
       - the env-loader, an executable script on SIM_HOST that sets the environment up and runs
         its arguments, for instance
           #!/bin/sh
           . /home/me/ppos/build/devel/setup.sh
           export ROS_IP=10.0.0.12
           exec "$@"
         roslaunch gives the remote processes this launch's ROS_MASTER_URI: it must name this
         host by an address SIM_HOST reaches (not localhost).
     A second simulator host: sim_host_2:=10.0.0.13 (and sim_address_2, sim_user_2,
     sim_env_loader_2 as above): the training then has num_sims:=2, simulator ppos_sim_0 on
     SIM_HOST and ppos_sim_1 on SIM_HOST_2 (sim.launch index:=0 and index:=1). More: one group
     per host in the same way, each with its own machine and index. -->
<launch>
  <arg name="sim_host" default="sim-host" doc="the simulator host, as ssh reaches it (name or address)"/>
  <arg name="sim_address" default="$(arg sim_host)" doc="the address the simulator advertises (its ROS_HOSTNAME): SIM_HOST's address on the private network"/>
  <arg name="sim_user" default="$(optenv USER root)" doc="the ssh user on SIM_HOST"/>
  <arg name="sim_env_loader" default="/opt/ppos/env.sh" doc="the env-loader script on SIM_HOST (see above)"/>
  <arg name="sim_host_2" default="" doc="a second simulator host (empty: none), as ssh reaches it"/>
  <arg name="sim_address_2" default="$(arg sim_host_2)" doc="the address of the second simulator host as roslaunch reaches it (default: sim_host_2)"/>
  <arg name="sim_user_2" default="$(arg sim_user)" doc="the ssh user on the second simulator host (default: sim_user)"/>
  <arg name="sim_env_loader_2" default="$(arg sim_env_loader)" doc="the env-loader script on the second simulator host (default: sim_env_loader)"/>
  <arg name="num_sims" value="$(eval 1 if sim_host_2 == '' else 2)"/>

  <!-- The training's arguments, passed to both sides (same names and defaults as train.launch). -->
  <arg name="task" default="HalfCheetah" doc="as train.launch's task"/>
  <arg name="method" default="ppos" doc="ppo, pporb or ppos"/>
  <arg name="seed" default="0" doc="as train.launch's seed (simulator k: seed + k)"/>
  <arg name="total_steps" default="" doc="as train.launch's (empty: the config's)"/>
  <arg name="alpha" default="default" doc="default, auto or a number, as train.launch's"/>
  <arg name="preset" default="default" doc="default or paper, as train.launch's"/>
  <arg name="num_envs" default="8" doc="environments per simulator"/>
  <arg name="num_threads" default="2" doc="threads stepping each simulator's environments"/>
  <arg name="bag" default="" doc="the run's bag, written by the trainer on this host (empty: none)"/>
  <arg name="tf_rate" default="20.0" doc="body poses on /tf per simulated second, as train.launch's (0: none)"/>

  <!-- Master and trainer on this host. -->
  <include file="$(find ppos)/launch/train.launch">
    <arg name="local_sim" value="false"/>
    <arg name="num_sims" value="$(arg num_sims)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="method" value="$(arg method)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="total_steps" value="$(arg total_steps)"/>
    <arg name="alpha" value="$(arg alpha)"/>
    <arg name="preset" value="$(arg preset)"/>
    <arg name="num_envs" value="$(arg num_envs)"/>
    <arg name="num_threads" value="$(arg num_threads)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="tf_rate" value="$(arg tf_rate)"/>
  </include>

  <!-- The simulator on SIM_HOST: the machine is this group's default, so sim.launch's node
       runs there. -->
  <group>
    <machine name="ppos_sim_host" address="$(arg sim_host)" user="$(arg sim_user)"
             env-loader="$(arg sim_env_loader)" timeout="20" default="true"/>
    <include file="$(find ppos)/launch/sim.launch">
      <arg name="address" value="$(arg sim_address)"/>
      <arg name="index" value="$(eval '' if num_sims == 1 else 0)"/>
      <arg name="task" value="$(arg task)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="num_envs" value="$(arg num_envs)"/>
      <arg name="num_threads" value="$(arg num_threads)"/>
      <arg name="tf_rate" value="$(arg tf_rate)"/>
    </include>
  </group>

  <!-- The second simulator on SIM_HOST_2. -->
  <group if="$(eval num_sims == 2)">
    <machine name="ppos_sim_host_2" address="$(arg sim_host_2)" user="$(arg sim_user_2)"
             env-loader="$(arg sim_env_loader_2)" timeout="20" default="true"/>
    <include file="$(find ppos)/launch/sim.launch">
      <arg name="address" value="$(arg sim_address_2)"/>
      <arg name="index" value="1"/>
      <arg name="task" value="$(arg task)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="num_envs" value="$(arg num_envs)"/>
      <arg name="num_threads" value="$(arg num_threads)"/>
      <arg name="tf_rate" value="$(arg tf_rate)"/>
    </include>
  </group>
</launch>
