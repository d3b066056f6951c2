<!--
  One 6-DoF arm, UR5-class proportions (upper arm 0.42 m, forearm 0.39 m) and UR-style
  joint names. The single source of both arms: harvest_bt/scene/robot.py attaches it
  twice with the prefixes "left/" and "right/" (MjSpec attach). No names carry a prefix.

  Zero configuration: the arm stretched horizontally along +x of its mount.
  shoulder_pan about mount z; shoulder_lift, elbow, wrist_1 about y (pitch);
  wrist_2 about z (yaw); wrist_3 about x (roll, the tool axis).
  Site "flange": +z along the tool axis (out of the arm), x pointing down at zero config.
  Joint speed limit of every joint: 3.14 rad/s (see robot.py VELOCITY_LIMITS and the
  <custom> numerics written by it).
-->
<mujoco model="arm">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="arm">
      <!-- No frictionloss (it was 0.2 N m, wrists 0.05): against position servos of
           kp 2000-20000 N m/rad it moved a held joint by < 3e-5 rad, and its 18 friction
           rows (every arm and tool joint) were most of the constraint solver's work:
           mj_step -22 % instructions on the robot scene without them. -->
      <joint armature="0.1" damping="1"/>
      <position kp="20000" dampratio="1" forcerange="-150 150"/>
      <default class="wrist">
        <joint armature="0.02" damping="0.2"/>
        <position kp="2000" dampratio="1" forcerange="-28 28"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.75 0.77 0.8 1"/>
      </default>
      <default class="collision">
        <geom contype="1" conaffinity="1" group="3" density="0"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- gravcomp from the upper arm on: the mount and the shoulder link only turn about
         vertical axes (pan, waist), which gravity gives exactly zero torque. -->
    <body name="mount" childclass="arm">
      <inertial mass="1.0" pos="0 0 0.03" diaginertia="0.003 0.003 0.003"/>
      <geom class="visual" type="cylinder" size="0.065 0.03" pos="0 0 0.03" rgba="0.2 0.2 0.22 1"/>
      <body name="shoulder_link" pos="0 0 0.1">
        <inertial mass="3.7" pos="0 0 0" diaginertia="0.0103 0.0103 0.0067"/>
        <joint name="shoulder_pan" axis="0 0 1" range="-3.14159 3.14159"/>
        <geom class="visual" type="cylinder" size="0.06 0.06" pos="0 0 -0.02"/>
        <geom class="collision" type="cylinder" size="0.06 0.06" pos="0 0 -0.02"/>
        <body name="upper_arm_link" gravcomp="1">
          <inertial mass="8.4" pos="0.21 0 0" diaginertia="0.015 0.134 0.134"/>
          <joint name="shoulder_lift" axis="0 1 0" range="-3.14159 3.14159"/>
          <geom class="visual" type="cylinder" size="0.06 0.06" quat="1 1 0 0" rgba="0.2 0.2 0.22 1"/>
          <geom class="visual" type="capsule" fromto="0.06 0 0 0.37 0 0" size="0.045"/>
          <geom class="collision" type="capsule" fromto="0.08 0 0 0.36 0 0" size="0.05"/>
          <body name="forearm_link" pos="0.42 0 0" gravcomp="1">
            <inertial mass="2.3" pos="0.19 0 0" diaginertia="0.004 0.031 0.031"/>
            <joint name="elbow" axis="0 1 0" range="-2.8 2.8"/>
            <geom class="visual" type="cylinder" size="0.05 0.05" quat="1 1 0 0" rgba="0.2 0.2 0.22 1"/>
            <geom class="visual" type="capsule" fromto="0.05 0 0 0.35 0 0" size="0.038"/>
            <geom class="collision" type="capsule" fromto="0.07 0 0 0.3 0 0" size="0.042"/>
            <body name="wrist_1_link" pos="0.39 0 0" gravcomp="1">
              <inertial mass="1.2" pos="0.04 0 0" diaginertia="0.0013 0.0013 0.0013"/>
              <joint name="wrist_1" class="wrist" axis="0 1 0" range="-6.28319 6.28319"/>
              <geom class="visual" type="cylinder" size="0.04 0.045" quat="1 1 0 0" rgba="0.2 0.2 0.22 1"/>
              <geom class="visual" type="capsule" fromto="0.03 0 0 0.06 0 0" size="0.035"/>
              <geom class="collision" type="sphere" size="0.045"/>
              <body name="wrist_2_link" pos="0.09 0 0" gravcomp="1">
                <inertial mass="1.2" pos="0.03 0 0" diaginertia="0.0013 0.0013 0.0013"/>
                <joint name="wrist_2" class="wrist" axis="0 0 1" range="-3.14159 3.14159"/>
                <geom class="visual" type="cylinder" size="0.038 0.04" rgba="0.2 0.2 0.22 1"/>
                <geom class="visual" type="capsule" fromto="0.03 0 0 0.05 0 0" size="0.033"/>
                <geom class="collision" type="sphere" size="0.036"/>
                <body name="wrist_3_link" pos="0.07 0 0" gravcomp="1">
                  <inertial mass="0.25" pos="0.01 0 0" diaginertia="0.0002 0.0002 0.0002"/>
                  <joint name="wrist_3" class="wrist" axis="1 0 0" range="-6.28319 6.28319"/>
                  <geom class="visual" type="cylinder" size="0.035 0.01" pos="0.01 0 0" quat="1 0 1 0"
                    rgba="0.2 0.2 0.22 1"/>
                  <site name="flange" pos="0.02 0 0" quat="0.70710678 0 0.70710678 0" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="forearm_link" body2="wrist_2_link"/>
    <exclude body1="wrist_1_link" body2="wrist_3_link"/>
  </contact>

  <actuator>
    <position name="shoulder_pan" joint="shoulder_pan" class="arm" ctrlrange="-3.14159 3.14159"/>
    <position name="shoulder_lift" joint="shoulder_lift" class="arm" ctrlrange="-3.14159 3.14159"/>
    <position name="elbow" joint="elbow" class="arm" ctrlrange="-2.8 2.8"/>
    <position name="wrist_1" joint="wrist_1" class="wrist" ctrlrange="-6.28319 6.28319"/>
    <position name="wrist_2" joint="wrist_2" class="wrist" ctrlrange="-3.14159 3.14159"/>
    <position name="wrist_3" joint="wrist_3" class="wrist" ctrlrange="-6.28319 6.28319"/>
  </actuator>
</mujoco>
