<!--
  InvertedPendulum: a cart on a rail (slider) carrying a hinged pole that must be kept upright.
  Reproduces the Gym InvertedPendulum-v2 task (there is no v3; v4 uses the same model),
  written from the facts of gym 0.26.2's MJCF and task code (compiled with MuJoCo 2.2.2), not
  copied.
  Quirks:
  * No compiler angle attribute, so angles are in degrees (hinge range [-90, 90] deg).
  * Every geom has contype 0, so there are no contacts.
  * The pole is tilted very slightly: fromto (0,0,0)->(0.001,0,0.6), so its CoM sits at (0.0005, 0, 0.3).
  * The actuator is explicitly ctrllimited with ctrlrange [-3, 3] (gym commit 3e006f3).
-->
<mujoco model="inverted pendulum">
  <compiler inertiafromgeom="true"/>
  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.02"/>
  <size nstack="3000"/>

  <default>
    <joint armature="0" damping="1" limited="true"/>
    <geom contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
    <motor ctrlrange="-3 3"/>
  </default>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 1" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" pos="0 0 0" axis="1 0 0" limited="true" range="-1 1" damping="1"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" pos="0 0 0" axis="0 1 0" range="-90 90" damping="1"/>
        <geom name="cpole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049" rgba="0 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="slide" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
