<!--
  Swimmer: planar 3-segment swimmer in a viscous medium (nq 5, nv 5, nu 2).
  Reproduces the Gym v2/v3 task "Swimmer" (swimmer.xml),
  written from the facts of gym 0.26.2's MJCF and task code (compiled with MuJoCo 2.2.2), not
  copied.
  Notable quirks:
    * Propulsion comes from MuJoCo's built-in inertia-box fluid model, enabled by the
      medium option density=4000, viscosity=0.1 (the only model here with a fluid).
    * No contacts at all. The gym XML achieved this with collision="predefined" and no
      <pair>s; this file uses the MuJoCo-3-compatible form (geom default contype=0,
      conaffinity=0, as in the Gymnasium XML), which gives the same dynamics.
    * The floor is visual only (contype/conaffinity 0 via the default).
    * The root joints (slider1, slider2, free_body_rot) act at the world origin while the
      torso segment spans x in [0.5, 1.5]; they are unlimited.
    * Angles in degrees; RK4, timestep 0.01; joint armature 0.1, no damping/stiffness.
-->
<mujoco model="swimmer">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option density="4000" integrator="RK4" timestep="0.01" viscosity="0.1"/>

  <default>
    <geom conaffinity="0" condim="1" contype="0" rgba="0.8 0.6 .4 1"/>
    <joint armature="0.1"/>
  </default>

  <worldbody>
    <light cutoff="100" diffuse="1 1 1" dir="-0 0 -1.3" directional="true" exponent="1"
           pos="0 0 1.3" specular=".1 .1 .1"/>
    <geom name="floor" type="plane" pos="0 0 -0.1" size="40 40 0.1" condim="3"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 0">
      <geom name="frontbody" type="capsule" density="1000" fromto="1.5 0 0 0.5 0 0" size="0.1"/>
      <joint name="slider1" type="slide" pos="0 0 0" axis="1 0 0" limited="false"/>
      <joint name="slider2" type="slide" pos="0 0 0" axis="0 1 0" limited="false"/>
      <joint name="free_body_rot" type="hinge" pos="0 0 0" axis="0 0 1" limited="false"/>
      <body name="mid" pos="0.5 0 0">
        <geom name="midbody" type="capsule" density="1000" fromto="0 0 0 -1 0 0" size="0.1"/>
        <joint name="motor1_rot" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-100 100"/>
        <body name="back" pos="-1 0 0">
          <geom name="backbody" type="capsule" density="1000" fromto="0 0 0 -1 0 0" size="0.1"/>
          <joint name="motor2_rot" type="hinge" pos="0 0 0" axis="0 0 1" limited="true" range="-100 100"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- action order: motor1_rot, motor2_rot -->
  <actuator>
    <motor name="motor1_rot" joint="motor1_rot" ctrllimited="true" ctrlrange="-1 1" gear="150.0"/>
    <motor name="motor2_rot" joint="motor2_rot" ctrllimited="true" ctrlrange="-1 1" gear="150.0"/>
  </actuator>
</mujoco>
