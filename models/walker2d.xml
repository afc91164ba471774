<!--
  Walker2d: planar biped (torso plus right and left thigh/leg/foot) that must walk forward along +x.
  Reproduces the Gym Walker2d-v2/v3 task (v4 uses the same model),
  written from the facts of gym 0.26.2's MJCF and task code (compiled with MuJoCo 2.2.2), not
  copied.
  Quirks:
  * The gym file used coordinate="global"; this file is the equivalent local-coordinate form,
    which compiles to the same model.
  * rootz has ref=1.25, so qpos0 = (0, 1.25, 0, 0 x 6) and qpos[1] equals the torso's world z.
  * Both legs occupy the same place in the x-z plane. Robot geoms have conaffinity 0, so they touch
    only the floor, never each other.
  * The two feet differ: right foot friction 0.9, left foot friction 1.9 (as in the v2/v3/v4 model;
    this is not the Gymnasium v5 model).
  * Leg joints rotate about (0,-1,0); angles are in degrees.
-->
<mujoco model="walker2d">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.002"/>

  <default>
    <joint armature="0.01" damping="0.1" limited="true"/>
    <geom contype="1" conaffinity="0" condim="3" density="1000" friction="0.7 0.1 0.1" rgba="0.8 0.6 0.4 1"/>
  </default>

  <worldbody>
    <light name="top" pos="0 0 1.3" dir="0 0 -1" directional="true" cutoff="100" exponent="1"
           diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <geom name="floor" type="plane" pos="0 0 0" size="40 40 40" conaffinity="1" condim="3"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" pos="0 0 -1.25" axis="1 0 0" limited="false"
             armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" pos="0 0 -1.25" axis="0 0 1" limited="false" ref="1.25"
             armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" pos="0 0 0" axis="0 1 0" limited="false"
             armature="0" damping="0" stiffness="0"/>
      <!-- world fromto (0,0,1.45)->(0,0,1.05) -->
      <geom name="torso_geom" type="capsule" fromto="0 0 0.2 0 0 -0.2" size="0.05" friction="0.9"/>

      <!-- Right leg -->
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" pos="0 0 0" axis="0 -1 0" range="-150 0"/>
        <geom name="thigh_geom" type="capsule" fromto="0 0 0 0 0 -0.45" size="0.05" friction="0.9"/>
        <body name="leg" pos="0 0 -0.7">
          <joint name="leg_joint" type="hinge" pos="0 0 0.25" axis="0 -1 0" range="-150 0"/>
          <geom name="leg_geom" type="capsule" fromto="0 0 0.25 0 0 -0.25" size="0.04" friction="0.9"/>
          <body name="foot" pos="0.2 0 -0.35">
            <joint name="foot_joint" type="hinge" pos="-0.2 0 0.1" axis="0 -1 0" range="-45 45"/>
            <!-- world fromto (0,0,0.1)->(0.2,0,0.1) -->
            <geom name="foot_geom" type="capsule" fromto="-0.2 0 0.1 0 0 0.1" size="0.06" friction="0.9"/>
          </body>
        </body>
      </body>

      <!-- Left leg (same geometry, different colour, foot friction 1.9) -->
      <body name="thigh_left" pos="0 0 -0.2">
        <joint name="thigh_left_joint" type="hinge" pos="0 0 0" axis="0 -1 0" range="-150 0"/>
        <geom name="thigh_left_geom" type="capsule" fromto="0 0 0 0 0 -0.45" size="0.05" friction="0.9"
              rgba="0.7 0.3 0.6 1"/>
        <body name="leg_left" pos="0 0 -0.7">
          <joint name="leg_left_joint" type="hinge" pos="0 0 0.25" axis="0 -1 0" range="-150 0"/>
          <geom name="leg_left_geom" type="capsule" fromto="0 0 0.25 0 0 -0.25" size="0.04" friction="0.9"
                rgba="0.7 0.3 0.6 1"/>
          <body name="foot_left" pos="0.2 0 -0.35">
            <joint name="foot_left_joint" type="hinge" pos="-0.2 0 0.1" axis="0 -1 0" range="-45 45"/>
            <geom name="foot_left_geom" type="capsule" fromto="-0.2 0 0.1 0 0 0.1" size="0.06" friction="1.9"
                  rgba="0.7 0.3 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Action order: thigh, leg, foot, thigh_left, leg_left, foot_left -->
  <actuator>
    <motor name="thigh_joint" joint="thigh_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="leg_joint" joint="leg_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="foot_joint" joint="foot_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="thigh_left_joint" joint="thigh_left_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="leg_left_joint" joint="leg_left_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="foot_left_joint" joint="foot_left_joint" gear="100" ctrllimited="true" ctrlrange="-1.0 1.0"/>
  </actuator>
</mujoco>
