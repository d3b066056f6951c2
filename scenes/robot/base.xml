<!--
  The robot's body without arms: a carriage on a rail along world y (the crop row), a
  torso with a waist yaw joint, and a head with the RGB-D camera. The arms (arm.xml)
  and tools (hand.xml, cutter_gripper.xml) are attached to the sites right_mount /
  left_mount by harvest_bt/scene/robot.py, which also writes robot.xml (generated,
  do not edit by hand: `python -m harvest_bt.scene.robot --write`).

  base/rail: slide along world +y, range -2 .. 2 m, position actuator.
  torso/waist: hinge about z, range -1.57 .. 1.57 rad, position actuator.
  head/rgbd: 640x480, fovy 54.5 deg = 69 deg horizontal at 4:3 (fx = fy = 465.6 px),
  at (0.06, 0, 1.62) m looking at (0.55, 0, 1.15) with the base at rail 0.
-->
<mujoco model="harvest_robot_base">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="robot">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.3 0.32 0.36 1"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="1" group="3" density="0"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="robot">
      <joint name="base/rail" type="slide" axis="0 1 0" range="-2 2" armature="5" damping="100"/>
      <inertial mass="60" pos="0 0 0.15" diaginertia="3 3 3"/>
      <geom class="visual" type="box" size="0.22 0.3 0.05" pos="0 0 0.13"/>
      <geom class="collision" type="box" size="0.22 0.3 0.05" pos="0 0 0.13"/>
      <geom class="visual" type="cylinder" size="0.07 0.03" pos="0 -0.2 0.07" quat="1 1 0 0"
        rgba="0.1 0.1 0.1 1"/>
      <geom class="visual" type="cylinder" size="0.07 0.03" pos="0 0.2 0.07" quat="1 1 0 0"
        rgba="0.1 0.1 0.1 1"/>
      <!-- No gravcomp on the torso and head: gravity acts along the waist axis (z) and
           across the rail (y), so compensating it adds exactly zero force to either
           joint; each compensated body costs mj_step ~0.4 %. -->
      <body name="torso" pos="0 0 0.2">
        <joint name="torso/waist" axis="0 0 1" range="-1.57 1.57" armature="1" damping="20"/>
        <inertial mass="20" pos="0 0 0.6" diaginertia="2 2 0.2"/>
        <geom class="visual" type="cylinder" size="0.09 0.4" pos="0 0 0.4"/>
        <geom class="collision" type="cylinder" size="0.09 0.4" pos="0 0 0.4"/>
        <geom class="visual" type="box" size="0.08 0.12 0.2" pos="0 0 0.85"/>
        <geom class="collision" type="box" size="0.08 0.12 0.2" pos="0 0 0.85"/>
        <geom class="visual" type="box" size="0.06 0.26 0.03" pos="0 0 0.82"/>
        <site name="right_mount" pos="0 -0.22 0.85" size="0.01" group="4"/>
        <site name="left_mount" pos="0 0.22 0.85" size="0.01" group="4"/>
        <body name="head" pos="0 0 1.36">
          <inertial mass="1.5" pos="0 0 0.05" diaginertia="0.01 0.01 0.01"/>
          <geom class="visual" type="cylinder" size="0.03 0.05" pos="0 0 0.0"/>
          <geom class="visual" type="box" size="0.04 0.09 0.04" pos="0.0 0 0.07"
            rgba="0.15 0.15 0.17 1"/>
          <camera name="head/rgbd" pos="0.06 0 0.06" mode="fixed" fovy="54.5"
            xyaxes="0 -1 0 0.69223 0 0.72168" resolution="640 480"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="base/rail" joint="base/rail" kp="6000" dampratio="1" ctrlrange="-2 2"
      forcerange="-600 600"/>
    <position name="torso/waist" joint="torso/waist" kp="2000" dampratio="1"
      ctrlrange="-1.57 1.57" forcerange="-300 300"/>
  </actuator>
</mujoco>
