<!--
  The greenhouse around the plants: floor (white ground sheet), the heating-pipe rail
  the robot rides on (along world y at x = 0), the trellis wire the stems hang from
  (along y at x = 0.55, z = 1.95), a collection bin and the lights. It is the root of
  every generated scene: harvest_bt/scene/generator.py attaches the robot and adds the
  procedural plants (plant.py) to it.

  Contacts: contype/conaffinity bit 1 = robot and rigid greenhouse parts, bit 2 = plant
  parts. Plant parts collide with the robot, the floor and the bin, not with each other;
  the robot does not collide with the floor (it cannot reach it, see the floor geom).
  bin: open box, inner floor at z = 0.52, rim at z = 0.70, centre (0.35, 0.50), on the left arm's side (it delivers).
-->
<mujoco model="greenhouse">
  <compiler angle="radian" autolimits="true"/>
  <!-- island="disable": the constraint solver takes the scene as one system instead of
       finding and solving its islands one by one. The same constraints, solver and
       tolerance (the robot-only scene steps bit for bit the same, the default plant scene
       within 1e-8 rad over 10 s); mj_step 5-15 % cheaper (bench_executor.py). -->
  <option timestep="0.002" integrator="implicitfast" cone="elliptic">
    <flag island="disable"/>
  </option>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="0" numslices="20" numstacks="12"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>
    <map znear="0.02" zfar="50"/>
  </visual>

  <default>
    <default class="greenhouse">
      <geom contype="1" conaffinity="1" group="0" friction="1 0.01 0.001"/>
      <default class="greenhouse_visual">
        <geom contype="0" conaffinity="0"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="ground" type="2d" builtin="checker" rgb1="0.82 0.82 0.80"
      rgb2="0.74 0.74 0.72" width="256" height="256"/>
    <material name="ground" texture="ground" texrepeat="8 8" reflectance="0"/>
    <material name="rail" rgba="0.55 0.56 0.58 1" specular="0.3"/>
    <material name="bin" rgba="0.15 0.35 0.75 1" specular="0.1"/>
    <material name="wire" rgba="0.6 0.6 0.6 1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0.3 0 3.5" dir="0 0 -1" directional="true" diffuse="0.55 0.55 0.55"
      specular="0.05 0.05 0.05" castshadow="false"/>
    <!-- The floor collides with plant parts (contype 2: a dropped truss lands on it) and
         not with the robot (bit 1): no robot geom can reach it (the shoulder pivots
         stay at z = 1.15; the farthest point, an open fingertip, is at most 1.135 m from
         them), and an infinite plane is a broad-phase candidate of every robot body in
         every step (~5 % of mj_step on the robot scene, callgrind). -->
    <geom name="floor" class="greenhouse" type="plane" size="0 0 0.05" material="ground"
      contype="0" conaffinity="2"/>
    <body name="rail" childclass="greenhouse">
      <geom name="rail" class="greenhouse_visual" type="cylinder" size="0.025 3"
        pos="0 -0.2 0.025" quat="1 1 0 0" material="rail"/>
      <geom name="rail/pipe2" class="greenhouse_visual" type="cylinder" size="0.025 3"
        pos="0 0.2 0.025" quat="1 1 0 0" material="rail"/>
    </body>
    <body name="trellis" childclass="greenhouse">
      <geom name="trellis" class="greenhouse_visual" type="cylinder" size="0.002 3"
        pos="0.55 0 1.95" quat="1 1 0 0" material="wire"/>
    </body>
    <body name="bin" pos="0.35 0.50 0" childclass="greenhouse">
      <geom name="bin" type="box" size="0.18 0.15 0.01" pos="0 0 0.51" material="bin"/>
      <geom name="bin/wall_xn" type="box" size="0.01 0.15 0.1" pos="-0.17 0 0.6" material="bin"/>
      <geom name="bin/wall_xp" type="box" size="0.01 0.15 0.1" pos="0.17 0 0.6" material="bin"/>
      <geom name="bin/wall_yn" type="box" size="0.18 0.01 0.1" pos="0 -0.14 0.6" material="bin"/>
      <geom name="bin/wall_yp" type="box" size="0.18 0.01 0.1" pos="0 0.14 0.6" material="bin"/>
      <geom name="bin/stand" class="greenhouse_visual" type="box" size="0.1 0.08 0.25"
        pos="0 0 0.25" rgba="0.4 0.4 0.42 1"/>
      <site name="bin/drop" pos="0 0 0.75" size="0.01" group="4"/>
    </body>
  </worldbody>
</mujoco>
