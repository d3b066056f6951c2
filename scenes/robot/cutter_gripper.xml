<!--
  Left tool: a cutter-gripper. A blade pair closes across the peduncle at the tool tip
  and a pair of claws, just behind the blades, holds the cut truss's peduncle.
  Attached to the left arm's flange by harvest_bt/scene/robot.py with the prefix "left/".
  Frame: +z out of the tool (approach direction); blades and claws close along x; the
  peduncle should lie along y (the cut axis) between them.
  blade_a / blade_b: slide joints 0 (open, 20 mm from the centre) .. 0.02 (closed,
  at the centre line), coupled equal. Actuator "blade": tendon "blade_closure" =
  25 * (blade_a + blade_b), so ctrl 0 = open .. 1 = closed. The blades are visual only
  (no contacts): whether a cut succeeds is decided geometrically by the executor.
  claw_a / claw_b: slide joints 0 .. 0.03 (opening from the centre line), coupled
  equal. Actuator "claw": tendon "claw_width" = claw_a + claw_b, ctrl = opening width
  in [m], 0 .. 0.06; grip force <= 15 N.
  Site "tcp": the blade crossing point, 8 mm in from the blade tips (blades and claws
  35 mm long, ending at z = 0.095). Site "claw_center": between the claw pads, 14 mm
  behind the blades along -y, level with the tcp; the pads (12 mm wide) span 8-20 mm
  behind them. The body is kept small so that the blades can get around a peduncle a
  few cm from the stem: its box ends 4 mm past the blades on the stem side (+y; it used
  to reach 15 mm past them, and the cutter met the stem before its blades reached cut
  points 3-4 cm from it), and 30 mm behind them on the truss side (-y). The top fruit
  of a truss hangs 50-70 mm along the peduncle from the cut point: with the box
  reaching 45 mm and the claws 22-38 mm behind the blades (before 2026-12-24), the
  housing and claws pressed it at most cuts (colour copick seeds 0-49: 100-300 N).
-->
<mujoco model="cutter_gripper">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="cutter">
      <joint type="slide" armature="0.01" damping="2"/>
      <default class="cutter_visual">
        <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.25 0.25 0.28 1"/>
      </default>
      <default class="cutter_collision">
        <geom contype="1" conaffinity="1" group="3" density="0" friction="1.2 0.02 0.001"
          solref="0.004 1" solimp="0.95 0.99 0.001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="cutter" childclass="cutter" gravcomp="1">
      <inertial mass="0.5" pos="0 0 0.03" diaginertia="0.0006 0.0006 0.0004"/>
      <geom class="cutter_visual" type="cylinder" size="0.035 0.01" pos="0 0 0.01"/>
      <geom class="cutter_visual" type="box" size="0.035 0.018 0.02" pos="0 -0.002 0.04"/>
      <geom class="cutter_collision" type="box" size="0.035 0.018 0.02" pos="0 -0.002 0.04"/>
      <!-- blades at the tip (y in [-0.01, 0.01]) -->
      <body name="blade_a_link" pos="0 0.012 0.06" gravcomp="1">
        <inertial mass="0.03" pos="0.02 0 0.03" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="blade_a" axis="-1 0 0" range="0 0.02"/>
        <geom class="cutter_visual" type="box" size="0.018 0.002 0.0175" pos="0.02 0 0.0175"
          rgba="0.85 0.85 0.9 1"/>
        
      </body>
      <body name="blade_b_link" pos="0 0.008 0.06" gravcomp="1">
        <inertial mass="0.03" pos="-0.02 0 0.03" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="blade_b" axis="1 0 0" range="0 0.02"/>
        <geom class="cutter_visual" type="box" size="0.018 0.002 0.0175" pos="-0.02 0 0.0175"
          rgba="0.85 0.85 0.9 1"/>
        
      </body>
      <!-- claws 20 mm behind the blades along -y -->
      <body name="claw_a_link" pos="0 -0.004 0.06" gravcomp="1">
        <inertial mass="0.04" pos="0.01 0 0.03" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="claw_a" axis="1 0 0" range="0 0.03"/>
        <geom class="cutter_visual" type="box" size="0.005 0.006 0.0175" pos="0.005 0 0.0175"
          rgba="0.1 0.45 0.8 1"/>
        <geom class="cutter_collision" type="box" size="0.005 0.006 0.0175" pos="0.005 0 0.0175"/>
      </body>
      <body name="claw_b_link" pos="0 -0.004 0.06" gravcomp="1">
        <inertial mass="0.04" pos="-0.01 0 0.03" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="claw_b" axis="-1 0 0" range="0 0.03"/>
        <geom class="cutter_visual" type="box" size="0.005 0.006 0.0175" pos="-0.005 0 0.0175"
          rgba="0.1 0.45 0.8 1"/>
        <geom class="cutter_collision" type="box" size="0.005 0.006 0.0175" pos="-0.005 0 0.0175"/>
      </body>
      <site name="tcp" pos="0 0.01 0.087" size="0.004" rgba="1 0 0 1" group="4"/>
      <site name="claw_center" pos="0 -0.004 0.087" size="0.004" rgba="0 0 1 1" group="4"/>
    </body>
  </worldbody>

  <contact>
    <exclude body1="blade_a_link" body2="blade_b_link"/>
    <exclude body1="claw_a_link" body2="claw_b_link"/>
  </contact>

  <tendon>
    <fixed name="blade_closure">
      <joint joint="blade_a" coef="25"/>
      <joint joint="blade_b" coef="25"/>
    </fixed>
    <fixed name="claw_width">
      <joint joint="claw_a" coef="1"/>
      <joint joint="claw_b" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="blade_coupling" joint1="blade_b" joint2="blade_a" polycoef="0 1 0 0 0"
      solref="0.005 1"/>
    <joint name="claw_coupling" joint1="claw_b" joint2="claw_a" polycoef="0 1 0 0 0"
      solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="blade" tendon="blade_closure" kp="2" dampratio="1" ctrlrange="0 1"
      forcerange="-1.6 1.6"/>
    <position name="claw" tendon="claw_width" kp="300" dampratio="1" ctrlrange="0 0.06"
      forcerange="-15 15"/>
  </actuator>
</mujoco>
