<mujoco model="harvest_robot">
  <compiler angle="radian"/>

  <option integrator="implicitfast"/>

  <size nkey="1"/>

  <default>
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

  <worldbody>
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
    <key name="home" qpos="0 0 -0.35 2 -2.5 2.07 0 0 0 0 0.03 0.03 0.35 2 -2.5 2.07 0 0 0.02 0.02" ctrl="0 0 -0.35 2 -2.5 2.07 0 0 0 0.06 0.35 2 -2.5 2.07 0 0 0.04"/>
  </keyframe>
</mujoco>
