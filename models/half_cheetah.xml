<!--
  HalfCheetah: planar 2-D cheetah (torso + two 3-link legs), 9 DoF, 6 motors.
  Reproduces the Gym v2/v3 task "HalfCheetah" (half_cheetah.xml),
  written from the facts of gym 0.26.2's MJCF and task code (compiled with MuJoCo 2.2.2), not
  copied.
  Notable quirks:
    * No integrator is set, so MuJoCo's default Euler integrator is used (the only task
      here that is not RK4); timestep 0.01, frame_skip 5 in the task code.
    * compiler settotalmass="14": geom-derived masses are rescaled so the total is 14 kg.
    * Angles in radians; "axisangle" rotations are about +y.
    * Robot geoms have conaffinity 0, floor conaffinity 1: only robot-vs-floor contacts.
    * Root joints (rootx, rootz, rooty) are unlimited with zero stiffness/damping/armature;
      the leg joints have individual stiffness/damping (the default stiffness 8 is always
      overridden).
-->
<mujoco model="cheetah">
  <compiler angle="radian" coordinate="local" inertiafromgeom="true" settotalmass="14"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <size nstack="300000"/>

  <default>
    <joint armature=".1" damping=".01" limited="true" stiffness="8"
           solreflimit=".02 1" solimplimit="0 .8 .03"/>
    <geom contype="1" conaffinity="0" condim="3" friction=".4 .1 .1"
          solref=".02 1" solimp="0.0 0.8 0.01" rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
  </default>

  <worldbody>
    <light cutoff="100" diffuse="1 1 1" dir="-0 0 -1.3" directional="true" exponent="1"
           pos="0 0 1.3" specular=".1 .1 .1"/>
    <geom name="floor" type="plane" pos="0 0 0" size="40 40 40" conaffinity="1" condim="3"
          rgba="0.8 0.9 0.8 1"/>

    <body name="torso" pos="0 0 .7">
      <joint name="rootx" type="slide" pos="0 0 0" axis="1 0 0"
             armature="0" damping="0" stiffness="0" limited="false"/>
      <joint name="rootz" type="slide" pos="0 0 0" axis="0 0 1"
             armature="0" damping="0" stiffness="0" limited="false"/>
      <joint name="rooty" type="hinge" pos="0 0 0" axis="0 1 0"
             armature="0" damping="0" stiffness="0" limited="false"/>
      <geom name="torso" type="capsule" fromto="-.5 0 0 .5 0 0" size="0.046"/>
      <geom name="head" type="capsule" pos=".6 0 .1" axisangle="0 1 0 .87" size="0.046 .15"/>

      <!-- back leg -->
      <body name="bthigh" pos="-.5 0 0">
        <joint name="bthigh" type="hinge" pos="0 0 0" axis="0 1 0" range="-.52 1.05"
               stiffness="240" damping="6"/>
        <geom name="bthigh" type="capsule" pos=".1 0 -.13" axisangle="0 1 0 -3.8" size="0.046 .145"/>
        <body name="bshin" pos=".16 0 -.25">
          <joint name="bshin" type="hinge" pos="0 0 0" axis="0 1 0" range="-.785 .785"
                 stiffness="180" damping="4.5"/>
          <geom name="bshin" type="capsule" pos="-.14 0 -.07" axisangle="0 1 0 -2.03" size="0.046 .15"/>
          <body name="bfoot" pos="-.28 0 -.14">
            <joint name="bfoot" type="hinge" pos="0 0 0" axis="0 1 0" range="-.4 .785"
                   stiffness="120" damping="3"/>
            <geom name="bfoot" type="capsule" pos=".03 0 -.097" axisangle="0 1 0 -.27" size="0.046 .094"/>
          </body>
        </body>
      </body>

      <!-- front leg -->
      <body name="fthigh" pos=".5 0 0">
        <joint name="fthigh" type="hinge" pos="0 0 0" axis="0 1 0" range="-1 .7"
               stiffness="180" damping="4.5"/>
        <geom name="fthigh" type="capsule" pos="-.07 0 -.12" axisangle="0 1 0 .52" size="0.046 .133"/>
        <body name="fshin" pos="-.14 0 -.24">
          <joint name="fshin" type="hinge" pos="0 0 0" axis="0 1 0" range="-1.2 .87"
                 stiffness="120" damping="3"/>
          <geom name="fshin" type="capsule" pos=".065 0 -.09" axisangle="0 1 0 -.6" size="0.046 .106"/>
          <body name="ffoot" pos=".13 0 -.18">
            <joint name="ffoot" type="hinge" pos="0 0 0" axis="0 1 0" range="-.5 .5"
                   stiffness="60" damping="1.5"/>
            <geom name="ffoot" type="capsule" pos=".045 0 -.07" axisangle="0 1 0 -.6" size="0.046 .07"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- action order: bthigh, bshin, bfoot, fthigh, fshin, ffoot -->
  <actuator>
    <motor name="bthigh" joint="bthigh" gear="120"/>
    <motor name="bshin"  joint="bshin"  gear="90"/>
    <motor name="bfoot"  joint="bfoot"  gear="60"/>
    <motor name="fthigh" joint="fthigh" gear="120"/>
    <motor name="fshin"  joint="fshin"  gear="60"/>
    <motor name="ffoot"  joint="ffoot"  gear="30"/>
  </actuator>
</mujoco>
