<!--
  Ant: quadruped with a spherical torso on a free joint and four 2-hinge legs
  (nq 15, nv 14, nu 8).
  Reproduces the Gym v2/v3 task "Ant" (ant.xml),
  written from the facts of gym 0.26.2's MJCF and task code (compiled with MuJoCo 2.2.2), not
  copied.
  Notable quirks:
    * qpos0 has every hinge at 0, which lies OUTSIDE the ankle ranges (|ankle| must be
      30..70 deg), so joint-limit constraints are active from the first step.
    * The custom numeric "init_qpos" is kept as in the original but is NOT used by any
      task version; the initial state is qpos0 = (0 0 0.75 1 0 0 0, 0 x 8).
    * Actuator (action) order hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3
      differs from the qpos order (hip_1 ... ankle_4).
    * The four ankle bodies are unnamed, as in the original (14 bodies incl. world).
    * Angles in degrees; RK4, timestep 0.01; geom density 5, margin 0.01; robot geoms have
      conaffinity 0, so they only collide with the floor.
-->
<mujoco model="ant">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.01"/>
  <custom>
    <numeric name="init_qpos" data="0.0 0.0 0.55 1.0 0.0 0.0 0.0 0.0 1.0 0.0 -1.0 0.0 -1.0 0.0 1.0"/>
  </custom>

  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom conaffinity="0" condim="3" density="5.0" friction="1 0.5 0.5" margin="0.01"
          rgba="0.8 0.6 0.4 1"/>
  </default>

  <worldbody>
    <light cutoff="100" diffuse="1 1 1" dir="-0 0 -1.3" directional="true" exponent="1"
           pos="0 0 1.3" specular=".1 .1 .1"/>
    <geom name="floor" type="plane" pos="0 0 0" size="40 40 40" conaffinity="1" condim="3"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 0.75">
      <joint name="root" type="free" pos="0 0 0" armature="0" damping="0" limited="false"
             margin="0.01"/>
      <geom name="torso_geom" type="sphere" pos="0 0 0" size="0.25"/>

      <body name="front_left_leg" pos="0 0 0">
        <geom name="aux_1_geom" type="capsule" fromto="0.0 0.0 0.0 0.2 0.2 0.0" size="0.08"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint name="hip_1" type="hinge" pos="0.0 0.0 0.0" axis="0 0 1" range="-30 30"/>
          <geom name="left_leg_geom" type="capsule" fromto="0.0 0.0 0.0 0.2 0.2 0.0" size="0.08"/>
          <body pos="0.2 0.2 0">
            <joint name="ankle_1" type="hinge" pos="0.0 0.0 0.0" axis="-1 1 0" range="30 70"/>
            <geom name="left_ankle_geom" type="capsule" fromto="0.0 0.0 0.0 0.4 0.4 0.0" size="0.08"/>
          </body>
        </body>
      </body>

      <body name="front_right_leg" pos="0 0 0">
        <geom name="aux_2_geom" type="capsule" fromto="0.0 0.0 0.0 -0.2 0.2 0.0" size="0.08"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint name="hip_2" type="hinge" pos="0.0 0.0 0.0" axis="0 0 1" range="-30 30"/>
          <geom name="right_leg_geom" type="capsule" fromto="0.0 0.0 0.0 -0.2 0.2 0.0" size="0.08"/>
          <body pos="-0.2 0.2 0">
            <joint name="ankle_2" type="hinge" pos="0.0 0.0 0.0" axis="1 1 0" range="-70 -30"/>
            <geom name="right_ankle_geom" type="capsule" fromto="0.0 0.0 0.0 -0.4 0.4 0.0" size="0.08"/>
          </body>
        </body>
      </body>

      <body name="back_leg" pos="0 0 0">
        <geom name="aux_3_geom" type="capsule" fromto="0.0 0.0 0.0 -0.2 -0.2 0.0" size="0.08"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint name="hip_3" type="hinge" pos="0.0 0.0 0.0" axis="0 0 1" range="-30 30"/>
          <geom name="back_leg_geom" type="capsule" fromto="0.0 0.0 0.0 -0.2 -0.2 0.0" size="0.08"/>
          <body pos="-0.2 -0.2 0">
            <joint name="ankle_3" type="hinge" pos="0.0 0.0 0.0" axis="-1 1 0" range="-70 -30"/>
            <geom name="third_ankle_geom" type="capsule" fromto="0.0 0.0 0.0 -0.4 -0.4 0.0" size="0.08"/>
          </body>
        </body>
      </body>

      <body name="right_back_leg" pos="0 0 0">
        <geom name="aux_4_geom" type="capsule" fromto="0.0 0.0 0.0 0.2 -0.2 0.0" size="0.08"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint name="hip_4" type="hinge" pos="0.0 0.0 0.0" axis="0 0 1" range="-30 30"/>
          <geom name="rightback_leg_geom" type="capsule" fromto="0.0 0.0 0.0 0.2 -0.2 0.0" size="0.08"/>
          <body pos="0.2 -0.2 0">
            <joint name="ankle_4" type="hinge" pos="0.0 0.0 0.0" axis="1 1 0" range="30 70"/>
            <geom name="fourth_ankle_geom" type="capsule" fromto="0.0 0.0 0.0 0.4 -0.4 0.0" size="0.08"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- action order: hip_4, ankle_4, hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3 -->
  <actuator>
    <motor name="hip_4"   joint="hip_4"   ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="ankle_4" joint="ankle_4" ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="hip_1"   joint="hip_1"   ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="ankle_1" joint="ankle_1" ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="hip_2"   joint="hip_2"   ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="ankle_2" joint="ankle_2" ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="hip_3"   joint="hip_3"   ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
    <motor name="ankle_3" joint="ankle_3" ctrllimited="true" ctrlrange="-1.0 1.0" gear="150"/>
  </actuator>
</mujoco>
