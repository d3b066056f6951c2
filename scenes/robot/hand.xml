<!--
  Right tool: a two-finger pinch hand for lifting leaves. Attached to the right arm's
  flange by harvest_bt/scene/robot.py with the prefix "right/".
  Frame: +z out of the tool (approach direction), fingers close along x.
  finger_a / finger_b: slide joints, each 0 .. 0.04 m (opening of that finger from the
  centre line), coupled equal by the equality "finger_coupling".
  Actuator "grip": position actuator on the tendon "grip_width" = finger_a + finger_b,
  so ctrl is the opening width between the pads in [m], 0 .. 0.08; pinch force <= 20 N.
  Site "tcp": the pinch point between the finger pads, 8 mm in from the fingertips
  (fingers 100 mm long and 8 mm thick, ending at z = 0.14; the palm's front at z = 0.04
  leaves a 92 mm deep mouth: a compound leaf reaches 70-100 mm either side of its midrib,
  so a hand coming in edge-on must take half a leaf before the pads meet the midrib),
  +z the approach direction. The palm is kept small so that the hand can pinch a leaf
  a few cm from the stem. Pads friction 0.3: they slide along a leaflet instead of
  dragging it (the hold itself is a weld once the grasp gate passes).
-->
<mujoco model="hand">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="hand">
      <joint type="slide" armature="0.01" damping="2" range="0 0.04"/>
      <default class="hand_visual">
        <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.25 0.25 0.28 1"/>
      </default>
      <default class="hand_collision">
        <geom contype="1" conaffinity="1" group="3" density="0" friction="0.3 0.005 0.0001"
          solref="0.004 1" solimp="0.95 0.99 0.001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="hand" childclass="hand" gravcomp="1">
      <inertial mass="0.4" pos="0 0 0.03" diaginertia="0.0005 0.0005 0.0004"/>
      <geom class="hand_visual" type="cylinder" size="0.035 0.01" pos="0 0 0.01"/>
      <geom class="hand_visual" type="box" size="0.04 0.02 0.01" pos="0 0 0.03"/>
      <geom class="hand_collision" type="box" size="0.04 0.02 0.01" pos="0 0 0.03"/>
      <body name="finger_a_link" pos="0 0 0.04" gravcomp="1">
        <inertial mass="0.03" pos="0.006 0 0.025" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="finger_a" axis="1 0 0"/>
        <geom class="hand_visual" type="box" size="0.004 0.012 0.05" pos="0.004 0 0.05" rgba="0.8 0.55 0.1 1"/>
        <geom class="hand_collision" type="box" size="0.004 0.012 0.05" pos="0.004 0 0.05"/>
      </body>
      <body name="finger_b_link" pos="0 0 0.04" gravcomp="1">
        <inertial mass="0.03" pos="-0.006 0 0.025" diaginertia="1e-5 1e-5 1e-5"/>
        <joint name="finger_b" axis="-1 0 0"/>
        <geom class="hand_visual" type="box" size="0.004 0.012 0.05" pos="-0.004 0 0.05" rgba="0.8 0.55 0.1 1"/>
        <geom class="hand_collision" type="box" size="0.004 0.012 0.05" pos="-0.004 0 0.05"/>
      </body>
      <site name="tcp" pos="0 0 0.132" size="0.004" rgba="1 0 0 1" group="4"/>
    </body>
  </worldbody>

  <contact>
    <exclude body1="finger_a_link" body2="finger_b_link"/>
  </contact>

  <tendon>
    <fixed name="grip_width">
      <joint joint="finger_a" coef="1"/>
      <joint joint="finger_b" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="finger_coupling" joint1="finger_b" joint2="finger_a" polycoef="0 1 0 0 0"
      solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="grip" tendon="grip_width" kp="300" dampratio="1" ctrlrange="0 0.08"
      forcerange="-20 20"/>
  </actuator>
</mujoco>
