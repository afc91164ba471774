<!--
  Hopper: planar one-legged hopper (torso, thigh, leg, foot) that must hop forward along +x.
  Reproduces the Gym Hopper-v2/v3 task (v4 uses the same model),
  written from the facts of gym 0.26.2's MJCF and task code (compiled with MuJoCo 2.2.2), not
  copied.
  Quirks:
  * The gym file used coordinate="global"; this file is the equivalent local-coordinate form
    (body/joint/geom positions relative to the parent), which compiles to the same model.
  * rootz has ref=1.25, so qpos0 = (0, 1.25, 0, 0, 0, 0) and qpos[1] equals the torso's world z.
  * Robot geoms have condim=1 but the floor has condim=3 (the larger wins); the foot's friction 2.0
    makes its effective sliding friction vs the floor 2.0, the other geoms 1.0 (max(0.9, 1)).
  * Leg joints rotate about (0,-1,0); angles are in degrees.
-->
<mujoco model="hopper">
  <compiler angle="degree" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.002"/>

  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom contype="1" conaffinity="1" condim="1" margin="0.001" solref="0.02 1" solimp="0.8 0.8 0.01"
          rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-0.4 0.4"/>
  </default>

  <worldbody>
    <light name="top" pos="0 0 1.3" dir="0 0 -1" directional="true" cutoff="100" exponent="1"
           diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <geom name="floor" type="plane" pos="0 0 0" size="20 20 0.125" conaffinity="1" condim="3"
          friction="1 0.005 0.0001" rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" pos="0 0 -1.25" axis="1 0 0" limited="false"
             armature="0" damping="0" stiffness="0"/>
      <joint name="rootz" type="slide" pos="0 0 -1.25" axis="0 0 1" limited="false" ref="1.25"
             armature="0" damping="0" stiffness="0"/>
      <joint name="rooty" type="hinge" pos="0 0 0" axis="0 1 0" limited="false"
             armature="0" damping="0" stiffness="0"/>
      <!-- world fromto (0,0,1.45)->(0,0,1.05) -->
      <geom name="torso_geom" type="capsule" fromto="0 0 0.2 0 0 -0.2" size="0.05" friction="0.9"/>

      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" pos="0 0 0" axis="0 -1 0" range="-150 0"/>
        <!-- world fromto (0,0,1.05)->(0,0,0.6) -->
        <geom name="thigh_geom" type="capsule" fromto="0 0 0 0 0 -0.45" size="0.05" friction="0.9"/>

        <body name="leg" pos="0 0 -0.7">
          <joint name="leg_joint" type="hinge" pos="0 0 0.25" axis="0 -1 0" range="-150 0"/>
          <!-- world fromto (0,0,0.6)->(0,0,0.1) -->
          <geom name="leg_geom" type="capsule" fromto="0 0 0.25 0 0 -0.25" size="0.04" friction="0.9"/>

          <body name="foot" pos="0.13 0 -0.35">
            <joint name="foot_joint" type="hinge" pos="-0.13 0 0.1" axis="0 -1 0" range="-45 45"/>
            <!-- world fromto (-0.13,0,0.1)->(0.26,0,0.1) -->
            <geom name="foot_geom" type="capsule" fromto="-0.26 0 0.1 0.13 0 0.1" size="0.06" friction="2.0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Action order: a[0] thigh_joint, a[1] leg_joint, a[2] foot_joint -->
  <actuator>
    <motor name="thigh_joint" joint="thigh_joint" gear="200" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="leg_joint" joint="leg_joint" gear="200" ctrllimited="true" ctrlrange="-1.0 1.0"/>
    <motor name="foot_joint" joint="foot_joint" gear="200" ctrllimited="true" ctrlrange="-1.0 1.0"/>
  </actuator>
</mujoco>
