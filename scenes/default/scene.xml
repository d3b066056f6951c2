<mujoco model="harvest_scene">
  <compiler angle="radian"/>

  <option integrator="implicitfast" cone="elliptic">
    <flag island="disable"/>
  </option>

  <size nkey="1"/>

  <visual>
    <quality shadowsize="0" numslices="20" numstacks="12"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>
    <map znear="0.02"/>
  </visual>

  <default>
    <default class="greenhouse">
      <geom friction="1 0.01 0.001"/>
      <default class="greenhouse_visual">
        <geom contype="0" conaffinity="0"/>
      </default>
    </default>
    <default class="robot">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" rgba="0.3 0.32 0.36 1" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" density="0"/>
      </default>
    </default>
    <default class="left/main">
      <default class="left/arm">
        <joint armature="0.1" damping="1"/>
        <general forcerange="-150 150" input="pos" biastype="affine" gainprm="20000" biasprm="0 -20000 1"/>
        <default class="left/wrist">
          <joint armature="0.02" damping="0.2"/>
          <general forcerange="-28 28" gainprm="2000" biasprm="0 -2000"/>
        </default>
        <default class="left/visual">
          <geom contype="0" conaffinity="0" group="2" rgba="0.75 0.77 0.8 1" density="0"/>
        </default>
        <default class="left/collision">
          <geom group="3" density="0"/>
        </default>
      </default>
    </default>
    <default class="left/cutter_gripper_main">
      <default class="left/cutter">
        <joint type="slide" armature="0.01" damping="2"/>
        <default class="left/cutter_visual">
          <geom contype="0" conaffinity="0" group="2" rgba="0.25 0.25 0.28 1" density="0"/>
        </default>
        <default class="left/cutter_collision">
          <geom group="3" friction="1.2 0.02 0.001" solref="0.004" solimp="0.95 0.99" density="0"/>
        </default>
      </default>
    </default>
    <default class="right/main">
      <default class="right/arm">
        <joint armature="0.1" damping="1"/>
        <general forcerange="-150 150" input="pos" biastype="affine" gainprm="20000" biasprm="0 -20000 1"/>
        <default class="right/wrist">
          <joint armature="0.02" damping="0.2"/>
          <general forcerange="-28 28" gainprm="2000" biasprm="0 -2000"/>
        </default>
        <default class="right/visual">
          <geom contype="0" conaffinity="0" group="2" rgba="0.75 0.77 0.8 1" density="0"/>
        </default>
        <default class="right/collision">
          <geom group="3" density="0"/>
        </default>
      </default>
    </default>
    <default class="right/hand_main">
      <default class="right/hand">
        <joint type="slide" range="0 0.04" armature="0.01" damping="2"/>
        <default class="right/hand_visual">
          <geom contype="0" conaffinity="0" group="2" rgba="0.25 0.25 0.28 1" density="0"/>
        </default>
        <default class="right/hand_collision">
          <geom group="3" friction="0.3" solref="0.004" solimp="0.95 0.99" density="0"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <texture type="2d" colorspace="auto" name="ground" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.74 0.74 0.72" width="256" height="256"/>
    <material name="ground" texture="ground" texrepeat="8 8"/>
    <material name="rail" specular="0.3" rgba="0.55 0.56 0.58 1"/>
    <material name="bin" specular="0.1" rgba="0.15 0.35 0.75 1"/>
    <material name="wire" rgba="0.6 0.6 0.6 1"/>
  </asset>

  <worldbody>
    <geom name="floor" class="greenhouse" size="0 0 0.05" type="plane" contype="0" conaffinity="2" material="ground"/>
    <light name="sun" castshadow="false" pos="0.3 0 3.5" diffuse="0.55 0.55 0.55" specular="0.05 0.05 0.05" type="directional"/>
    <body name="rail" childclass="greenhouse">
      <geom name="rail" class="greenhouse_visual" size="0.025 3" pos="0 -0.2 0.025" quat="0.707107 0.707107 0 0" type="cylinder" material="rail"/>
      <geom name="rail/pipe2" class="greenhouse_visual" size="0.025 3" pos="0 0.2 0.025" quat="0.707107 0.707107 0 0" type="cylinder" material="rail"/>
    </body>
    <body name="trellis" childclass="greenhouse">
      <geom name="trellis" class="greenhouse_visual" size="0.002 3" pos="0.55 0 1.95" quat="0.707107 0.707107 0 0" type="cylinder" material="wire"/>
    </body>
    <body name="bin" childclass="greenhouse" pos="0.35 0.5 0">
      <geom name="bin" size="0.18 0.15 0.01" pos="0 0 0.51" type="box" material="bin"/>
      <geom name="bin/wall_xn" size="0.01 0.15 0.1" pos="-0.17 0 0.6" type="box" material="bin"/>
      <geom name="bin/wall_xp" size="0.01 0.15 0.1" pos="0.17 0 0.6" type="box" material="bin"/>
      <geom name="bin/wall_yn" size="0.18 0.01 0.1" pos="0 -0.14 0.6" type="box" material="bin"/>
      <geom name="bin/wall_yp" size="0.18 0.01 0.1" pos="0 0.14 0.6" type="box" material="bin"/>
      <geom name="bin/stand" class="greenhouse_visual" size="0.1 0.08 0.25" pos="0 0 0.25" type="box" rgba="0.4 0.4 0.42 1"/>
      <site name="bin/drop" size="0.01" pos="0 0 0.75" group="4"/>
    </body>
    <body name="base" childclass="robot">
      <inertial pos="0 0 0.15" mass="60" diaginertia="3 3 3"/>
      <joint name="base/rail" type="slide" range="-2 2" armature="5" damping="100" axis="0 1 0"/>
      <geom class="visual" size="0.22 0.3 0.05" pos="0 0 0.13" type="box"/>
      <geom class="collision" size="0.22 0.3 0.05" pos="0 0 0.13" type="box"/>
      <geom class="visual" size="0.07 0.03" pos="0 -0.2 0.07" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 1"/>
      <geom class="visual" size="0.07 0.03" pos="0 0.2 0.07" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.1 0.1 0.1 1"/>
      <body name="torso" pos="0 0 0.2">
        <inertial pos="0 0 0.6" mass="20" diaginertia="2 2 0.2"/>
        <joint name="torso/waist" range="-1.57 1.57" armature="1" damping="20"/>
        <geom class="visual" size="0.09 0.4" pos="0 0 0.4" type="cylinder"/>
        <geom class="collision" size="0.09 0.4" pos="0 0 0.4" type="cylinder"/>
        <geom class="visual" size="0.08 0.12 0.2" pos="0 0 0.85" type="box"/>
        <geom class="collision" size="0.08 0.12 0.2" pos="0 0 0.85" type="box"/>
        <geom class="visual" size="0.06 0.26 0.03" pos="0 0 0.82" type="box"/>
        <site name="right_mount" size="0.01" pos="0 -0.22 0.85" group="4"/>
        <site name="left_mount" size="0.01" pos="0 0.22 0.85" group="4"/>
        <body name="head" pos="0 0 1.36">
          <inertial pos="0 0 0.05" mass="1.5" diaginertia="0.01 0.01 0.01"/>
          <geom class="visual" size="0.03 0.05" type="cylinder"/>
          <geom class="visual" size="0.04 0.09 0.04" pos="0 0 0.07" type="box" rgba="0.15 0.15 0.17 1"/>
          <camera name="head/rgbd" quat="0.650428 0.277386 -0.277386 -0.650428" resolution="640 480" pos="0.06 0 0.06" fovy="54.5"/>
        </body>
        <frame pos="0 0.22 0.85">
          <body name="left/mount" childclass="left/arm">
            <inertial pos="0 0 0.03" mass="1" diaginertia="0.003 0.003 0.003"/>
            <geom class="left/visual" size="0.065 0.03" pos="0 0 0.03" type="cylinder" rgba="0.2 0.2 0.22 1"/>
            <body name="left/shoulder_link" pos="0 0 0.1">
              <inertial pos="0 0 0" mass="3.7" diaginertia="0.0103 0.0103 0.0067"/>
              <joint name="left/shoulder_pan" range="-3.14159 3.14159"/>
              <geom class="left/visual" size="0.06 0.06" pos="0 0 -0.02" type="cylinder"/>
              <geom class="left/collision" size="0.06 0.06" pos="0 0 -0.02" type="cylinder"/>
              <body name="left/upper_arm_link" gravcomp="1">
                <inertial pos="0.21 0 0" mass="8.4" diaginertia="0.015 0.134 0.134"/>
                <joint name="left/shoulder_lift" range="-3.14159 3.14159" axis="0 1 0"/>
                <geom class="left/visual" size="0.06 0.06" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                <geom class="left/visual" size="0.045 0.155" pos="0.215 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                <geom class="left/collision" size="0.05 0.14" pos="0.22 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                <body name="left/forearm_link" pos="0.42 0 0" gravcomp="1">
                  <inertial pos="0.19 0 0" mass="2.3" diaginertia="0.004 0.031 0.031"/>
                  <joint name="left/elbow" range="-2.8 2.8" axis="0 1 0"/>
                  <geom class="left/visual" size="0.05 0.05" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                  <geom class="left/visual" size="0.038 0.15" pos="0.2 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                  <geom class="left/collision" size="0.042 0.115" pos="0.185 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                  <body name="left/wrist_1_link" pos="0.39 0 0" gravcomp="1">
                    <inertial pos="0.04 0 0" mass="1.2" diaginertia="0.0013 0.0013 0.0013"/>
                    <joint name="left/wrist_1" class="left/wrist" range="-6.28319 6.28319" axis="0 1 0"/>
                    <geom class="left/visual" size="0.04 0.045" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                    <geom class="left/visual" size="0.035 0.015" pos="0.045 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                    <geom class="left/collision" size="0.045"/>
                    <body name="left/wrist_2_link" pos="0.09 0 0" gravcomp="1">
                      <inertial pos="0.03 0 0" mass="1.2" diaginertia="0.0013 0.0013 0.0013"/>
                      <joint name="left/wrist_2" class="left/wrist" range="-3.14159 3.14159"/>
                      <geom class="left/visual" size="0.038 0.04" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                      <geom class="left/visual" size="0.033 0.01" pos="0.04 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                      <geom class="left/collision" size="0.036"/>
                      <body name="left/wrist_3_link" pos="0.07 0 0" gravcomp="1">
                        <inertial pos="0.01 0 0" mass="0.25" diaginertia="0.0002 0.0002 0.0002"/>
                        <joint name="left/wrist_3" class="left/wrist" range="-6.28319 6.28319" axis="1 0 0"/>
                        <geom class="left/visual" size="0.035 0.01" pos="0.01 0 0" quat="0.707107 0 0.707107 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                        <site name="left/flange" pos="0.02 0 0" quat="0.707107 0 0.707107 0"/>
                        <frame pos="0.02 0 0" quat="0.707107 0 0.707107 0">
                          <body name="left/cutter" childclass="left/cutter" gravcomp="1">
                            <inertial pos="0 0 0.03" mass="0.5" diaginertia="0.0006 0.0006 0.0004"/>
                            <geom class="left/cutter_visual" size="0.035 0.01" pos="0 0 0.01" type="cylinder"/>
                            <geom class="left/cutter_visual" size="0.035 0.018 0.02" pos="0 -0.002 0.04" type="box"/>
                            <geom class="left/cutter_collision" size="0.035 0.018 0.02" pos="0 -0.002 0.04" type="box"/>
                            <site name="left/tcp" size="0.004" pos="0 0.01 0.087" group="4" rgba="1 0 0 1"/>
                            <site name="left/claw_center" size="0.004" pos="0 -0.004 0.087" group="4" rgba="0 0 1 1"/>
                            <body name="left/blade_a_link" pos="0 0.012 0.06" gravcomp="1">
                              <inertial pos="0.02 0 0.03" mass="0.03" diaginertia="1e-05 1e-05 1e-05"/>
                              <joint name="left/blade_a" range="0 0.02" axis="-1 0 0"/>
                              <geom class="left/cutter_visual" size="0.018 0.002 0.0175" pos="0.02 0 0.0175" type="box" rgba="0.85 0.85 0.9 1"/>
                            </body>
                            <body name="left/blade_b_link" pos="0 0.008 0.06" gravcomp="1">
                              <inertial pos="-0.02 0 0.03" mass="0.03" diaginertia="1e-05 1e-05 1e-05"/>
                              <joint name="left/blade_b" range="0 0.02" axis="1 0 0"/>
                              <geom class="left/cutter_visual" size="0.018 0.002 0.0175" pos="-0.02 0 0.0175" type="box" rgba="0.85 0.85 0.9 1"/>
                            </body>
                            <body name="left/claw_a_link" pos="0 -0.004 0.06" gravcomp="1">
                              <inertial pos="0.01 0 0.03" mass="0.04" diaginertia="1e-05 1e-05 1e-05"/>
                              <joint name="left/claw_a" range="0 0.03" axis="1 0 0"/>
                              <geom class="left/cutter_visual" size="0.005 0.006 0.0175" pos="0.005 0 0.0175" type="box" rgba="0.1 0.45 0.8 1"/>
                              <geom class="left/cutter_collision" size="0.005 0.006 0.0175" pos="0.005 0 0.0175" type="box"/>
                            </body>
                            <body name="left/claw_b_link" pos="0 -0.004 0.06" gravcomp="1">
                              <inertial pos="-0.01 0 0.03" mass="0.04" diaginertia="1e-05 1e-05 1e-05"/>
                              <joint name="left/claw_b" range="0 0.03" axis="-1 0 0"/>
                              <geom class="left/cutter_visual" size="0.005 0.006 0.0175" pos="-0.005 0 0.0175" type="box" rgba="0.1 0.45 0.8 1"/>
                              <geom class="left/cutter_collision" size="0.005 0.006 0.0175" pos="-0.005 0 0.0175" type="box"/>
                            </body>
                          </body>
                        </frame>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </frame>
        <frame pos="0 -0.22 0.85">
          <body name="right/mount" childclass="right/arm">
            <inertial pos="0 0 0.03" mass="1" diaginertia="0.003 0.003 0.003"/>
            <geom class="right/visual" size="0.065 0.03" pos="0 0 0.03" type="cylinder" rgba="0.2 0.2 0.22 1"/>
            <body name="right/shoulder_link" pos="0 0 0.1">
              <inertial pos="0 0 0" mass="3.7" diaginertia="0.0103 0.0103 0.0067"/>
              <joint name="right/shoulder_pan" range="-3.14159 3.14159"/>
              <geom class="right/visual" size="0.06 0.06" pos="0 0 -0.02" type="cylinder"/>
              <geom class="right/collision" size="0.06 0.06" pos="0 0 -0.02" type="cylinder"/>
              <body name="right/upper_arm_link" gravcomp="1">
                <inertial pos="0.21 0 0" mass="8.4" diaginertia="0.015 0.134 0.134"/>
                <joint name="right/shoulder_lift" range="-3.14159 3.14159" axis="0 1 0"/>
                <geom class="right/visual" size="0.06 0.06" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                <geom class="right/visual" size="0.045 0.155" pos="0.215 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                <geom class="right/collision" size="0.05 0.14" pos="0.22 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                <body name="right/forearm_link" pos="0.42 0 0" gravcomp="1">
                  <inertial pos="0.19 0 0" mass="2.3" diaginertia="0.004 0.031 0.031"/>
                  <joint name="right/elbow" range="-2.8 2.8" axis="0 1 0"/>
                  <geom class="right/visual" size="0.05 0.05" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                  <geom class="right/visual" size="0.038 0.15" pos="0.2 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                  <geom class="right/collision" size="0.042 0.115" pos="0.185 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                  <body name="right/wrist_1_link" pos="0.39 0 0" gravcomp="1">
                    <inertial pos="0.04 0 0" mass="1.2" diaginertia="0.0013 0.0013 0.0013"/>
                    <joint name="right/wrist_1" class="right/wrist" range="-6.28319 6.28319" axis="0 1 0"/>
                    <geom class="right/visual" size="0.04 0.045" quat="0.707107 0.707107 0 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                    <geom class="right/visual" size="0.035 0.015" pos="0.045 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                    <geom class="right/collision" size="0.045"/>
                    <body name="right/wrist_2_link" pos="0.09 0 0" gravcomp="1">
                      <inertial pos="0.03 0 0" mass="1.2" diaginertia="0.0013 0.0013 0.0013"/>
                      <joint name="right/wrist_2" class="right/wrist" range="-3.14159 3.14159"/>
                      <geom class="right/visual" size="0.038 0.04" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                      <geom class="right/visual" size="0.033 0.01" pos="0.04 0 0" quat="0.707107 0 -0.707107 0" type="capsule"/>
                      <geom class="right/collision" size="0.036"/>
                      <body name="right/wrist_3_link" pos="0.07 0 0" gravcomp="1">
                        <inertial pos="0.01 0 0" mass="0.25" diaginertia="0.0002 0.0002 0.0002"/>
                        <joint name="right/wrist_3" class="right/wrist" range="-6.28319 6.28319" axis="1 0 0"/>
                        <geom class="right/visual" size="0.035 0.01" pos="0.01 0 0" quat="0.707107 0 0.707107 0" type="cylinder" rgba="0.2 0.2 0.22 1"/>
                        <site name="right/flange" pos="0.02 0 0" quat="0.707107 0 0.707107 0"/>
                        <frame pos="0.02 0 0" quat="0.707107 0 0.707107 0">
                          <body name="right/hand" childclass="right/hand" gravcomp="1">
                            <inertial pos="0 0 0.03" mass="0.4" diaginertia="0.0005 0.0005 0.0004"/>
                            <geom class="right/hand_visual" size="0.035 0.01" pos="0 0 0.01" type="cylinder"/>
                            <geom class="right/hand_visual" size="0.04 0.02 0.01" pos="0 0 0.03" type="box"/>
                            <geom class="right/hand_collision" size="0.04 0.02 0.01" pos="0 0 0.03" type="box"/>
                            <site name="right/tcp" size="0.004" pos="0 0 0.132" group="4" rgba="1 0 0 1"/>
                            <body name="right/finger_a_link" pos="0 0 0.04" gravcomp="1">
                              <inertial pos="0.006 0 0.025" mass="0.03" diaginertia="1e-05 1e-05 1e-05"/>
                              <joint name="right/finger_a" axis="1 0 0"/>
                              <geom class="right/hand_visual" size="0.004 0.012 0.05" pos="0.004 0 0.05" type="box" rgba="0.8 0.55 0.1 1"/>
                              <geom class="right/hand_collision" size="0.004 0.012 0.05" pos="0.004 0 0.05" type="box"/>
                            </body>
                            <body name="right/finger_b_link" pos="0 0 0.04" gravcomp="1">
                              <inertial pos="-0.006 0 0.025" mass="0.03" diaginertia="1e-05 1e-05 1e-05"/>
                              <joint name="right/finger_b" axis="-1 0 0"/>
                              <geom class="right/hand_visual" size="0.004 0.012 0.05" pos="-0.004 0 0.05" type="box" rgba="0.8 0.55 0.1 1"/>
                              <geom class="right/hand_collision" size="0.004 0.012 0.05" pos="-0.004 0 0.05" type="box"/>
                            </body>
                          </body>
                        </frame>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </frame>
      </body>
    </body>
    <body name="plant0/stem" pos="0.562531 -0.3 0">
      <geom name="plant0/stem" size="0.011 0.975" pos="0 0 0.975" quat="0 1 0 0" type="capsule" contype="2" rgba="0.36 0.3 0.14 1"/>
      <body name="plant0/leaf0" pos="0 0 1.37455" quat="0.673104 -0.00228165 0.00207668 0.739542">
        <inertial pos="0.130007 0 0" mass="0.0297683" diaginertia="3.07616e-05 8.54563e-05 0.000105693"/>
        <joint name="plant0/leaf0/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0632747" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant0/leaf0/petiole" size="0.0025 0.101265" pos="0.101265 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet0" size="0.039998 0.0188016 0.0015" pos="0.0595747 0.0276548 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet1" size="0.039998 0.0188016 0.0015" pos="0.0595747 -0.0276548 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet2" size="0.039998 0.0188016 0.0015" pos="0.100486 0.0276548 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet3" size="0.039998 0.0188016 0.0015" pos="0.100486 -0.0276548 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet4" size="0.039998 0.0188016 0.0015" pos="0.141397 0.0276548 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet5" size="0.039998 0.0188016 0.0015" pos="0.141397 -0.0276548 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet6" size="0.039998 0.0188016 0.0015" pos="0.182309 0.0276548 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet7" size="0.039998 0.0188016 0.0015" pos="0.182309 -0.0276548 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf0/leaflet8" size="0.039998 0.0188016 0.0015" pos="0.20253 0 0" type="ellipsoid" contype="2" group="1" rgba="0.362149 0.52 0.1144 1" density="0"/>
      </body>
      <body name="plant0/leaf1" pos="0 0 1.28441" quat="0.0715062 -0.292747 0.0219597 0.953259">
        <inertial pos="0.116964 0 0" mass="0.0252809" diaginertia="1.8949e-05 5.12411e-05 6.34458e-05"/>
        <joint name="plant0/leaf1/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0400127" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant0/leaf1/petiole" size="0.0025 0.0888501" pos="0.0888501 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet0" size="0.0337063 0.0189479 0.0015" pos="0.0580837 0.0233046 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet1" size="0.0337063 0.0189479 0.0015" pos="0.0580837 -0.0233046 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet2" size="0.0337063 0.0189479 0.0015" pos="0.0922755 0.0233046 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet3" size="0.0337063 0.0189479 0.0015" pos="0.0922755 -0.0233046 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet4" size="0.0337063 0.0189479 0.0015" pos="0.126467 0.0233046 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet5" size="0.0337063 0.0189479 0.0015" pos="0.126467 -0.0233046 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet6" size="0.0337063 0.0189479 0.0015" pos="0.160659 0.0233046 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet7" size="0.0337063 0.0189479 0.0015" pos="0.160659 -0.0233046 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf1/leaflet8" size="0.0337063 0.0189479 0.0015" pos="0.1777 0 0" type="ellipsoid" contype="2" group="1" rgba="0.383531 0.52 0.1144 1" density="0"/>
      </body>
      <body name="plant0/leaf2" pos="0 0 1.17288" quat="0.0237256 -0.259673 0.00638179 0.965384">
        <inertial pos="0.111041 0 0" mass="0.0271668" diaginertia="2.74678e-05 5.43016e-05 7.20878e-05"/>
        <joint name="plant0/leaf2/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0426663" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant0/leaf2/petiole" size="0.0025 0.0832411" pos="0.0832411 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet0" size="0.0399728 0.0220748 0.0015" pos="0.0573286 0.0276373 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet1" size="0.0399728 0.0220748 0.0015" pos="0.0573286 -0.0276373 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet2" size="0.0399728 0.0220748 0.0015" pos="0.101801 0.0276373 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet3" size="0.0399728 0.0220748 0.0015" pos="0.101801 -0.0276373 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet4" size="0.0399728 0.0220748 0.0015" pos="0.146273 0.0276373 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet5" size="0.0399728 0.0220748 0.0015" pos="0.146273 -0.0276373 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
        <geom name="plant0/leaf2/leaflet6" size="0.0399728 0.0220748 0.0015" pos="0.166482 0 0" type="ellipsoid" contype="2" group="1" rgba="0.402745 0.52 0.1144 1" density="0"/>
      </body>
    </body>
    <body name="plant1/stem" pos="0.56651 0 0">
      <geom name="plant1/stem" size="0.011 0.975" pos="0 0 0.975" quat="0 1 0 0" type="capsule" contype="2" rgba="0.36 0.3 0.14 1"/>
      <body name="plant1/leaf0" pos="0 0 1.40205" quat="-0.133244 -0.359752 -0.0519888 0.92202">
        <inertial pos="0.146524 0 0" mass="0.0376611" diaginertia="5.98948e-05 0.000114005 0.000153582"/>
        <joint name="plant1/leaf0/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0663822" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant1/leaf0/petiole" size="0.0025 0.107617" pos="0.107617 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet0" size="0.0506427 0.0241546 0.0015" pos="0.0805161 0.0350146 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet1" size="0.0506427 0.0241546 0.0015" pos="0.0805161 -0.0350146 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet2" size="0.0506427 0.0241546 0.0015" pos="0.135073 0.0350146 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet3" size="0.0506427 0.0241546 0.0015" pos="0.135073 -0.0350146 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet4" size="0.0506427 0.0241546 0.0015" pos="0.18963 0.0350146 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet5" size="0.0506427 0.0241546 0.0015" pos="0.18963 -0.0350146 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf0/leaflet6" size="0.0506427 0.0241546 0.0015" pos="0.215233 0 0" type="ellipsoid" contype="2" group="1" rgba="0.407691 0.52 0.1144 1" density="0"/>
      </body>
      <body name="plant1/leaf1" pos="0 0 1.27591" quat="-0.145414 -0.140474 -0.0208623 0.979125">
        <inertial pos="0.112673 0 0" mass="0.0268702" diaginertia="2.19326e-05 5.91427e-05 7.3376e-05"/>
        <joint name="plant1/leaf1/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0475039" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant1/leaf1/petiole" size="0.0025 0.0880363" pos="0.0880363 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet0" size="0.0353071 0.019226 0.0015" pos="0.0512745 0.0244115 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet1" size="0.0353071 0.019226 0.0015" pos="0.0512745 -0.0244115 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet2" size="0.0353071 0.019226 0.0015" pos="0.0869238 0.0244115 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet3" size="0.0353071 0.019226 0.0015" pos="0.0869238 -0.0244115 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet4" size="0.0353071 0.019226 0.0015" pos="0.122573 0.0244115 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet5" size="0.0353071 0.019226 0.0015" pos="0.122573 -0.0244115 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet6" size="0.0353071 0.019226 0.0015" pos="0.158222 0.0244115 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet7" size="0.0353071 0.019226 0.0015" pos="0.158222 -0.0244115 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
        <geom name="plant1/leaf1/leaflet8" size="0.0353071 0.019226 0.0015" pos="0.176073 0 0" type="ellipsoid" contype="2" group="1" rgba="0.363961 0.52 0.1144 1" density="0"/>
      </body>
    </body>
    <body name="plant2/stem" pos="0.554265 0.3 0">
      <geom name="plant2/stem" size="0.011 0.975" pos="0 0 0.975" quat="0 1 0 0" type="capsule" contype="2" rgba="0.36 0.3 0.14 1"/>
      <body name="plant2/leaf0" pos="0 0 1.45202" quat="0.765554 0.0522257 0.0626494 -0.63818">
        <inertial pos="0.140068 0 0" mass="0.0293497" diaginertia="2.55847e-05 9.31549e-05 0.000109872"/>
        <joint name="plant2/leaf0/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0663197" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant2/leaf0/petiole" size="0.0025 0.107677" pos="0.107677 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet0" size="0.0366115 0.0202519 0.0015" pos="0.0644702 0.0253133 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet1" size="0.0366115 0.0202519 0.0015" pos="0.0644702 -0.0253133 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet2" size="0.0366115 0.0202519 0.0015" pos="0.108595 0.0253133 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet3" size="0.0366115 0.0202519 0.0015" pos="0.108595 -0.0253133 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet4" size="0.0366115 0.0202519 0.0015" pos="0.15272 0.0253133 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet5" size="0.0366115 0.0202519 0.0015" pos="0.15272 -0.0253133 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet6" size="0.0366115 0.0202519 0.0015" pos="0.196844 0.0253133 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet7" size="0.0366115 0.0202519 0.0015" pos="0.196844 -0.0253133 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf0/leaflet8" size="0.0366115 0.0202519 0.0015" pos="0.215354 0 0" type="ellipsoid" contype="2" group="1" rgba="0.3809 0.52 0.1144 1" density="0"/>
      </body>
      <body name="plant2/leaf1" pos="0 0 1.26796" quat="-0.465349 -0.0664876 -0.0350821 0.881929">
        <inertial pos="0.141115 0 0" mass="0.0304045" diaginertia="3.80681e-05 8.73539e-05 0.000112263"/>
        <joint name="plant2/leaf1/hinge" stiffness="0.6" range="-0.6 1.6" springref="0.0693573" armature="0.0005" damping="0.03" frictionloss="0.003" axis="0 -1 0" limited="true"/>
        <geom name="plant2/leaf1/petiole" size="0.0025 0.103682" pos="0.103682 0 0" quat="0.707107 0 -0.707107 0" type="capsule" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet0" size="0.0447153 0.0220854 0.0015" pos="0.0753893 0.0309163 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet1" size="0.0447153 0.0220854 0.0015" pos="0.0753893 -0.0309163 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet2" size="0.0447153 0.0220854 0.0015" pos="0.130074 0.0309163 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet3" size="0.0447153 0.0220854 0.0015" pos="0.130074 -0.0309163 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet4" size="0.0447153 0.0220854 0.0015" pos="0.184758 0.0309163 0" quat="0.889293 0 0 0.457338" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet5" size="0.0447153 0.0220854 0.0015" pos="0.184758 -0.0309163 0" quat="0.889293 0 0 -0.457338" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
        <geom name="plant2/leaf1/leaflet6" size="0.0447153 0.0220854 0.0015" pos="0.207365 0 0" type="ellipsoid" contype="2" group="1" rgba="0.40301 0.52 0.1144 1" density="0"/>
      </body>
    </body>
    <body name="plant0/truss0" pos="0.55464 -0.292336 1.29746">
      <joint name="plant0/truss0/free" type="free"/>
      <geom name="plant0/truss0/peduncle" size="0.004 0.0300274" pos="-0.0205531 0.019961 -0.00898732" quat="0.80601 0.412376 0.42461 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss0/rachis" size="0.0035 0.0729896" pos="-0.0758488 0.0736634 -0.0725819" quat="0.93492 0.247229 0.254563 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss0/fruit0" size="0.0328611" pos="-0.0327174 0.0684211 -0.0724378" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss0/calyx0" size="0.0147875 0.0147875 0.00394333" pos="-0.0327174 0.0684211 -0.0422056" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss0/fruit1" size="0.0205038" pos="-0.0790047 0.0538628 -0.086084" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss0/calyx1" size="0.0092267 0.0092267 0.00246045" pos="-0.0790047 0.0538628 -0.0672205" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss0/fruit2" size="0.0309448" pos="-0.0668735 0.0994561 -0.122529" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss0/calyx2" size="0.0139252 0.0139252 0.00371338" pos="-0.0668735 0.0994561 -0.0940593" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss0/fruit3" size="0.0226348" pos="-0.113281 0.0847745 -0.140222" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss0/calyx3" size="0.0101857 0.0101857 0.00271618" pos="-0.113281 0.0847745 -0.119398" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
    </body>
    <body name="plant0/truss1" pos="0.553097 -0.305657 1.17002">
      <joint name="plant0/truss1/free" type="free"/>
      <geom name="plant0/truss1/peduncle" size="0.004 0.0312428" pos="-0.0266404 -0.0159766 -0.00333909" quat="0.743934 -0.343693 0.573095 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss1/rachis" size="0.0035 0.0816624" pos="-0.0972338 -0.0583125 -0.0702556" quat="0.943011 -0.171145 0.285377 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss1/fruit0" size="0.0297078" pos="-0.0780622 -0.0191025 -0.060551" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss1/calyx0" size="0.0133685 0.0133685 0.00356494" pos="-0.0780622 -0.0191025 -0.0332198" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss1/fruit1" size="0.0292308" pos="-0.0747418 -0.0720912 -0.0903489" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss1/calyx1" size="0.0131538 0.0131538 0.00350769" pos="-0.0747418 -0.0720912 -0.0634565" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss1/fruit2" size="0.0257552" pos="-0.118296 -0.0469184 -0.117148" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss1/calyx2" size="0.0115898 0.0115898 0.00309062" pos="-0.118296 -0.0469184 -0.0934534" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant0/truss1/fruit3" size="0.0349581" pos="-0.114245 -0.101125 -0.156626" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant0/truss1/calyx3" size="0.0157312 0.0157312 0.00419498" pos="-0.114245 -0.101125 -0.124465" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
    </body>
    <body name="plant1/truss0" pos="0.557819 -0.00674256 1.30273">
      <joint name="plant1/truss0/free" type="free"/>
      <geom name="plant1/truss0/peduncle" size="0.004 0.031351" pos="-0.0242906 -0.0188443 -0.00614335" quat="0.77329 -0.388649 0.500974 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/rachis" size="0.0035 0.135963" pos="-0.128732 -0.0998685 -0.102816" quat="0.912643 -0.250552 0.322965 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit0" size="0.0308223" pos="-0.077054 -0.0285694 -0.0641972" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx0" size="0.01387 0.01387 0.00369868" pos="-0.077054 -0.0285694 -0.0358407" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit1" size="0.0278803" pos="-0.0705322 -0.082947 -0.0864021" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx1" size="0.0125461 0.0125461 0.00334564" pos="-0.0705322 -0.082947 -0.0607522" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit2" size="0.0246536" pos="-0.118557 -0.067013 -0.108322" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx2" size="0.0110941 0.0110941 0.00295844" pos="-0.118557 -0.067013 -0.085641" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit3" size="0.0272875" pos="-0.115351 -0.117117 -0.136103" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx3" size="0.0122794 0.0122794 0.0032745" pos="-0.115351 -0.117117 -0.110999" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit4" size="0.0333423" pos="-0.167346 -0.0960653 -0.167305" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx4" size="0.015004 0.015004 0.00400108" pos="-0.167346 -0.0960653 -0.13663" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit5" size="0.0340107" pos="-0.156582 -0.155911 -0.19312" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx5" size="0.0153048 0.0153048 0.00408128" pos="-0.156582 -0.155911 -0.16183" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss0/fruit6" size="0.0253669" pos="-0.207963 -0.135651 -0.209623" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss0/calyx6" size="0.0114151 0.0114151 0.00304403" pos="-0.207963 -0.135651 -0.186286" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
    </body>
    <body name="plant1/truss1" pos="0.556868 0.00529356 1.19638">
      <joint name="plant1/truss1/free" type="free"/>
      <geom name="plant1/truss1/peduncle" size="0.004 0.0389027" pos="-0.0334362 0.0183558 -0.00764888" quat="0.773504 0.305001 0.555578 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss1/rachis" size="0.0035 0.0936224" pos="-0.121 0.0664265 -0.0856711" quat="0.935861 0.169571 0.308884 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss1/fruit0" size="0.0293478" pos="-0.0680649 0.0641498 -0.0668856" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss1/calyx0" size="0.0132065 0.0132065 0.00352174" pos="-0.0680649 0.0641498 -0.0398856" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss1/fruit1" size="0.0212602" pos="-0.108367 0.0400885 -0.0858647" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss1/calyx1" size="0.0095671 0.0095671 0.00255123" pos="-0.108367 0.0400885 -0.0663053" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss1/fruit2" size="0.0324897" pos="-0.108492 0.0892107 -0.124161" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss1/calyx2" size="0.0146203 0.0146203 0.00389876" pos="-0.108492 0.0892107 -0.0942703" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss1/fruit3" size="0.0318065" pos="-0.154063 0.0555503 -0.150544" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss1/calyx3" size="0.0143129 0.0143129 0.00381678" pos="-0.154063 0.0555503 -0.121282" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant1/truss1/fruit4" size="0.0235905" pos="-0.153554 0.105828 -0.169395" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant1/truss1/calyx4" size="0.0106157 0.0106157 0.00283086" pos="-0.153554 0.105828 -0.147692" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
    </body>
    <body name="plant2/truss0" pos="0.544211 0.304462 1.37797">
      <joint name="plant2/truss0/free" type="free"/>
      <geom name="plant2/truss0/peduncle" size="0.004 0.0379632" pos="-0.0339193 0.0150509 -0.00800976" quat="0.778135 0.254751 0.574115 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss0/rachis" size="0.0035 0.0775015" pos="-0.120526 0.0534809 -0.067826" quat="0.913361 0.165137 0.372157 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss0/fruit0" size="0.0234596" pos="-0.0723853 0.0526518 -0.0574345" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss0/calyx0" size="0.0105568 0.0105568 0.00281516" pos="-0.0723853 0.0526518 -0.0358516" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss0/fruit1" size="0.0207803" pos="-0.107005 0.0292935 -0.0746807" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss0/calyx1" size="0.00935114 0.00935114 0.00249364" pos="-0.107005 0.0292935 -0.0555629" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss0/fruit2" size="0.0260683" pos="-0.112068 0.0725432 -0.0998943" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss0/calyx2" size="0.0117307 0.0117307 0.00312819" pos="-0.112068 0.0725432 -0.0759115" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss0/fruit3" size="0.0229777" pos="-0.148247 0.0456705 -0.116729" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss0/calyx3" size="0.01034 0.01034 0.00275732" pos="-0.148247 0.0456705 -0.0955898" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss0/fruit4" size="0.0213613" pos="-0.154124 0.0870851 -0.135038" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss0/calyx4" size="0.00961258 0.00961258 0.00256336" pos="-0.154124 0.0870851 -0.115386" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
    </body>
    <body name="plant2/truss1" pos="0.544312 0.295317 1.19916">
      <joint name="plant2/truss1/free" type="free"/>
      <geom name="plant2/truss1/peduncle" size="0.004 0.0336511" pos="-0.0287511 -0.0135278 -0.0110802" quat="0.815251 -0.246551 0.524003 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/rachis" size="0.0035 0.138694" pos="-0.135705 -0.063851 -0.130634" quat="0.943956 -0.140525 0.298663 0" type="capsule" contype="2" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit0" size="0.0294366" pos="-0.0805618 -0.0118797 -0.075676" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx0" size="0.0132465 0.0132465 0.00353239" pos="-0.0805618 -0.0118797 -0.0485943" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit1" size="0.0339073" pos="-0.0807102 -0.0679538 -0.110278" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx1" size="0.0152583 0.0152583 0.00406888" pos="-0.0807102 -0.0679538 -0.0790835" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit2" size="0.0266057" pos="-0.123044 -0.0343709 -0.133108" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx2" size="0.0119725 0.0119725 0.00319268" pos="-0.123044 -0.0343709 -0.108631" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit3" size="0.0343189" pos="-0.124016 -0.0886936 -0.170953" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx3" size="0.0154435 0.0154435 0.00411826" pos="-0.124016 -0.0886936 -0.13938" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit4" size="0.0274984" pos="-0.166794 -0.0541665 -0.194264" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx4" size="0.0123743 0.0123743 0.00329981" pos="-0.166794 -0.0541665 -0.168965" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit5" size="0.0263784" pos="-0.170166 -0.103388 -0.223276" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx5" size="0.0118703 0.0118703 0.00316541" pos="-0.170166 -0.103388 -0.199007" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
      <geom name="plant2/truss1/fruit6" size="0.0293032" pos="-0.210854 -0.073302 -0.256332" contype="2" rgba="0.8 0.07 0.05 1" density="950"/>
      <geom name="plant2/truss1/calyx6" size="0.0131864 0.0131864 0.00351638" pos="-0.210854 -0.073302 -0.229373" type="ellipsoid" contype="0" conaffinity="0" rgba="0.28 0.36 0.12 1" density="600"/>
    </body>
  </worldbody>

  <contact>
    <exclude body1="left/forearm_link" body2="left/wrist_2_link"/>
    <exclude body1="left/wrist_1_link" body2="left/wrist_3_link"/>
    <exclude body1="left/blade_a_link" body2="left/blade_b_link"/>
    <exclude body1="left/claw_a_link" body2="left/claw_b_link"/>
    <exclude body1="right/forearm_link" body2="right/wrist_2_link"/>
    <exclude body1="right/wrist_1_link" body2="right/wrist_3_link"/>
    <exclude body1="right/finger_a_link" body2="right/finger_b_link"/>
  </contact>

  <tendon>
    <fixed name="left/blade_closure" springlength="0">
      <joint joint="left/blade_a" coef="25"/>
      <joint joint="left/blade_b" coef="25"/>
    </fixed>
    <fixed name="left/claw_width" springlength="0">
      <joint joint="left/claw_a" coef="1"/>
      <joint joint="left/claw_b" coef="1"/>
    </fixed>
    <fixed name="right/grip_width" springlength="0">
      <joint joint="right/finger_a" coef="1"/>
      <joint joint="right/finger_b" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="left/blade_coupling" joint1="left/blade_b" joint2="left/blade_a" solref="0.005"/>
    <joint name="left/claw_coupling" joint1="left/claw_b" joint2="left/claw_a" solref="0.005"/>
    <joint name="right/finger_coupling" joint1="right/finger_b" joint2="right/finger_a" solref="0.005"/>
    <weld name="plant0/truss0/peduncle_weld" body1="plant0/stem" body2="plant0/truss0" solref="0.01"/>
    <weld name="plant0/truss1/peduncle_weld" body1="plant0/stem" body2="plant0/truss1" solref="0.01"/>
    <weld name="plant1/truss0/peduncle_weld" body1="plant1/stem" body2="plant1/truss0" solref="0.01"/>
    <weld name="plant1/truss1/peduncle_weld" body1="plant1/stem" body2="plant1/truss1" solref="0.01"/>
    <weld name="plant2/truss0/peduncle_weld" body1="plant2/stem" body2="plant2/truss0" solref="0.01"/>
    <weld name="plant2/truss1/peduncle_weld" body1="plant2/stem" body2="plant2/truss1" solref="0.01"/>
    <connect name="hold/right/plant0/leaf0" body1="right/hand" body2="plant0/leaf0" anchor="0 0 0" active="false" solref="0.01"/>
    <connect name="hold/right/plant0/leaf1" body1="right/hand" body2="plant0/leaf1" anchor="0 0 0" active="false" solref="0.01"/>
    <connect name="hold/right/plant0/leaf2" body1="right/hand" body2="plant0/leaf2" anchor="0 0 0" active="false" solref="0.01"/>
    <connect name="hold/right/plant1/leaf0" body1="right/hand" body2="plant1/leaf0" anchor="0 0 0" active="false" solref="0.01"/>
    <connect name="hold/right/plant1/leaf1" body1="right/hand" body2="plant1/leaf1" anchor="0 0 0" active="false" solref="0.01"/>
    <connect name="hold/right/plant2/leaf0" body1="right/hand" body2="plant2/leaf0" anchor="0 0 0" active="false" solref="0.01"/>
    <connect name="hold/right/plant2/leaf1" body1="right/hand" body2="plant2/leaf1" anchor="0 0 0" active="false" solref="0.01"/>
    <weld name="hold/right/plant0/truss0" body1="right/hand" body2="plant0/truss0" active="false" solref="0.01"/>
    <weld name="hold/left/plant0/truss0" body1="left/cutter" body2="plant0/truss0" active="false" solref="0.01"/>
    <weld name="hold/right/plant0/truss1" body1="right/hand" body2="plant0/truss1" active="false" solref="0.01"/>
    <weld name="hold/left/plant0/truss1" body1="left/cutter" body2="plant0/truss1" active="false" solref="0.01"/>
    <weld name="hold/right/plant1/truss0" body1="right/hand" body2="plant1/truss0" active="false" solref="0.01"/>
    <weld name="hold/left/plant1/truss0" body1="left/cutter" body2="plant1/truss0" active="false" solref="0.01"/>
    <weld name="hold/right/plant1/truss1" body1="right/hand" body2="plant1/truss1" active="false" solref="0.01"/>
    <weld name="hold/left/plant1/truss1" body1="left/cutter" body2="plant1/truss1" active="false" solref="0.01"/>
    <weld name="hold/right/plant2/truss0" body1="right/hand" body2="plant2/truss0" active="false" solref="0.01"/>
    <weld name="hold/left/plant2/truss0" body1="left/cutter" body2="plant2/truss0" active="false" solref="0.01"/>
    <weld name="hold/right/plant2/truss1" body1="right/hand" body2="plant2/truss1" active="false" solref="0.01"/>
    <weld name="hold/left/plant2/truss1" body1="left/cutter" body2="plant2/truss1" active="false" solref="0.01"/>
  </equality>

  <actuator>
    <general name="base/rail" joint="base/rail" ctrlrange="-2 2" forcerange="-600 600" input="pos" biastype="affine" gainprm="6000" biasprm="0 -6000 -1593.22"/>
    <general name="torso/waist" joint="torso/waist" ctrlrange="-1.57 1.57" forcerange="-300 300" input="pos" biastype="affine" gainprm="2000" biasprm="0 -2000 -160.257"/>
    <general name="left/shoulder_pan" class="left/arm" joint="left/shoulder_pan" ctrlrange="-3.14159 3.14159" biasprm="0 -20000 -371.571"/>
    <general name="left/shoulder_lift" class="left/arm" joint="left/shoulder_lift" ctrlrange="-3.14159 3.14159" biasprm="0 -20000 -299.258"/>
    <general name="left/elbow" class="left/arm" joint="left/elbow" ctrlrange="-2.8 2.8" biasprm="0 -20000 -134.155"/>
    <general name="left/wrist_1" class="left/wrist" joint="left/wrist_1" ctrlrange="-6.28319 6.28319" biasprm="0 -2000 -17.6492"/>
    <general name="left/wrist_2" class="left/wrist" joint="left/wrist_2" ctrlrange="-3.14159 3.14159" biasprm="0 -2000 -15.9385"/>
    <general name="left/wrist_3" class="left/wrist" joint="left/wrist_3" ctrlrange="-6.28319 6.28319" biasprm="0 -2000 -12.8604"/>
    <general name="left/blade" tendon="left/blade_closure" ctrlrange="0 1" forcerange="-1.6 1.6" input="pos" biastype="affine" gainprm="2" biasprm="0 -2 -0.0159999"/>
    <general name="left/claw" tendon="left/claw_width" ctrlrange="0 0.06" forcerange="-15 15" input="pos" biastype="affine" gainprm="300" biasprm="0 -300 -5.47723"/>
    <general name="right/shoulder_pan" class="right/arm" joint="right/shoulder_pan" ctrlrange="-3.14159 3.14159" biasprm="0 -20000 -370.588"/>
    <general name="right/shoulder_lift" class="right/arm" joint="right/shoulder_lift" ctrlrange="-3.14159 3.14159" biasprm="0 -20000 -299.196"/>
    <general name="right/elbow" class="right/arm" joint="right/elbow" ctrlrange="-2.8 2.8" biasprm="0 -20000 -134.102"/>
    <general name="right/wrist_1" class="right/wrist" joint="right/wrist_1" ctrlrange="-6.28319 6.28319" biasprm="0 -2000 -17.2886"/>
    <general name="right/wrist_2" class="right/wrist" joint="right/wrist_2" ctrlrange="-3.14159 3.14159" biasprm="0 -2000 -15.1611"/>
    <general name="right/wrist_3" class="right/wrist" joint="right/wrist_3" ctrlrange="-6.28319 6.28319" biasprm="0 -2000 -12.8443"/>
    <general name="right/grip" tendon="right/grip_width" ctrlrange="0 0.08" forcerange="-20 20" input="pos" biastype="affine" gainprm="300" biasprm="0 -300 -4.89898"/>
  </actuator>

  <custom>
    <numeric name="velocity_limit/base/rail" size="1" data="0.5"/>
    <numeric name="velocity_limit/torso/waist" size="1" data="1"/>
    <numeric name="velocity_limit/left/shoulder_pan" size="1" data="3.14"/>
    <numeric name="velocity_limit/left/shoulder_lift" size="1" data="3.14"/>
    <numeric name="velocity_limit/left/elbow" size="1" data="3.14"/>
    <numeric name="velocity_limit/left/wrist_1" size="1" data="3.14"/>
    <numeric name="velocity_limit/left/wrist_2" size="1" data="3.14"/>
    <numeric name="velocity_limit/left/wrist_3" size="1" data="3.14"/>
    <numeric name="velocity_limit/right/shoulder_pan" size="1" data="3.14"/>
    <numeric name="velocity_limit/right/shoulder_lift" size="1" data="3.14"/>
    <numeric name="velocity_limit/right/elbow" size="1" data="3.14"/>
    <numeric name="velocity_limit/right/wrist_1" size="1" data="3.14"/>
    <numeric name="velocity_limit/right/wrist_2" size="1" data="3.14"/>
    <numeric name="velocity_limit/right/wrist_3" size="1" data="3.14"/>
  </custom>

  <keyframe>
    <key name="home" qpos="0 0 -0.35 2 -2.5 2.07 0 0 0 0 0.03 0.03 0.35 2 -2.5 2.07 0 0 0.02 0.02 0 0 0 0 0 0 0 0.55464 -0.292336 1.29746 1 0 0 0 0.553097 -0.305657 1.17002 1 0 0 0 0.557819 -0.00674256 1.30273 1 0 0 0 0.556868 0.00529356 1.19638 1 0 0 0 0.544211 0.304462 1.37797 1 0 0 0 0.544312 0.295317 1.19916 1 0 0 0" ctrl="0 0 -0.35 2 -2.5 2.07 0 0 0 0.06 0.35 2 -2.5 2.07 0 0 0.04"/>
  </keyframe>
</mujoco>
