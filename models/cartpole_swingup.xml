<!--
  Cart-pole swing-up: a cart on a rail with an unactuated hinged pole that hangs down at the
  start and must be swung up and balanced (tasks/CartPoleSwingUp.yaml). Written for this
  package, not a Gym task.
  * qpos = (slider, hinge); hinge angle 0 = pole upright (the geom points up +z from the hinge),
    pi = hanging down. The hinge is unlimited, so the angle winds.
  * The rail is 4 m long; the slider is limited to [-1.8, 1.8] m (soft limits stop the cart).
  * One motor pushes the cart: gear 20, control range [-1, 1] (at most 20 N).
  * No contacts (contype 0 everywhere).
-->
<mujoco model="cartpole_swingup">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" gravity="0 0 -9.81" integrator="RK4"/>
  <size nstack="3000"/>

  <default>
    <joint damping="0.05"/>
    <geom contype="0" conaffinity="0" rgba="0.7 0.5 0.3 1"/>
  </default>

  <worldbody>
    <light name="top" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0 0 -0.8" size="3 3 0.1" rgba="0.9 0.9 0.9 1"/>
    <geom name="rail" type="capsule" fromto="-2 0 0 2 0 0" size="0.02" rgba="0.3 0.3 0.7 1"/>
    <site name="centre" pos="0 0 0" size="0.02" rgba="1 0 0 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-1.8 1.8" damping="0.5"/>
      <geom name="cart" type="box" size="0.15 0.1 0.06" mass="1.0" rgba="0.3 0.6 0.3 1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" limited="false"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.8" size="0.03" mass="0.2"/>
        <site name="tip" pos="0 0 0.8" size="0.04" rgba="0.9 0.2 0.2 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="push" joint="slider" gear="20" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
