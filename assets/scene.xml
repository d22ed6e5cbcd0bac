<!--
  The recycling game of the paper's Fig. 2: the arm of robot.xml behind a table
  with two slots, a container for boxes on the robot's right, a sweeper that clears
  the table, and two of each object (large ball B, box c, small ball b).

  Frame: the robot stands at the origin facing +x; its left is +y.  The table top
  (geom `table_top`, a box whose top face is at z = 0.40) spans x 0.20..0.60 and
  y -0.30..0.30.  Sites `slot_left` (y = +0.12) and `slot_right` (y = -0.12) mark the
  slot centres on the playing surface.

  The playing surface (class "surface") is a shallow profile across y, laid on the
  table top; no point of it is more than 9 mm above z = 0.40:
    * the right slot is the bottom of a 1.9-degree V (it centres balls); right of it
      a strip of thick felt (class "catch", high rolling friction, contact priority
      over the objects) stops a ball rolling back from a blocked kick;
    * from it a 1.7-degree ramp rises leftwards to the left slot, which is a small
      dimple (1 mm drop on its right side, 3 mm rise on its left side); across x the
      dimple is a 1 mm deep V too (geoms surface_pit_*, 5.7 degrees), so the left slot
      is a pit that re-centres a ball pushed along x by an off-centre collision;
    * left of the dimple a flat shelf runs to the table's left edge, where balls
      kicked to the left fall off onto the floor.
  A ball kicked leftwards from the right slot must climb the ramp; if an object sits
  in the left slot the ball stops against it and rolls back down into the right
  slot (the blocked kick of the paper's section 5).  A rail along the right edge
  keeps returning balls on the table, and two 9 mm lane rails along y (x = 0.352 and
  0.448, from the right rail to short of the left slot) keep a ball deflected by an
  off-centre collision in line with the slots.

  Collision bits: world and objects contype 1; robot geoms contype 2 / conaffinity 0,
  so the robot touches only boxes (conaffinity 3) and, through the explicit pairs
  below, the balls with low finger friction.  Objects out of play are parked 1 m
  below the floor, where nothing collides with them and no camera sees them.
-->
<mujoco model="recycling">
  <include file="robot.xml"/>

  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="1">
    <flag autoreset="disable"/>
  </option>
  <size memory="8M"/>

  <statistic center="0.35 0 0.45" extent="1.0"/>

  <visual>
    <global offwidth="1280" offheight="960" azimuth="180" elevation="-30"/>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.25 0.25 0.25" specular="0 0 0"/>
    <quality shadowsize="4096"/>
  </visual>

  <default>
    <default class="static">
      <geom contype="1" conaffinity="1" friction="1.0 0.005 0.0001"/>
      <default class="surface">
        <geom type="box" material="felt"/>
      </default>
      <default class="catch">
        <geom type="box" material="catch" priority="3" condim="6" friction="1.0 0.005 0.02"/>
      </default>
    </default>
    <default class="decor">
      <geom contype="0" conaffinity="0" group="0"/>
    </default>
    <default class="object">
      <geom contype="1" conaffinity="1" solref="0.004 1"/>
      <default class="ball">
        <geom type="sphere" priority="1" condim="6"/>
      </default>
      <default class="box">
        <geom type="box" conaffinity="3" condim="3" friction="1.0 0.005 0.0001"/>
      </default>
    </default>
  </default>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.55 0.65 0.78" rgb2="0.12 0.14 0.18"
             width="256" height="256"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.30 0.32 0.34" rgb2="0.24 0.26 0.28"
             width="300" height="300"/>
    <material name="floor" texture="floor" texrepeat="8 8" reflectance="0.05"/>
    <material name="wood" rgba="0.55 0.38 0.22 1"/>
    <material name="felt" rgba="0.16 0.42 0.28 1"/>
    <material name="catch" rgba="0.12 0.33 0.22 1"/>
    <material name="slot_mark" rgba="0.85 0.85 0.80 1"/>
    <material name="rail" rgba="0.45 0.30 0.18 1"/>
    <material name="container" rgba="0.20 0.35 0.75 1"/>
    <material name="sweeper" rgba="0.80 0.75 0.15 1"/>
    <material name="large_ball" rgba="0.85 0.15 0.12 1"/>
    <material name="box" rgba="0.95 0.70 0.15 1"/>
    <material name="small_ball" rgba="0.20 0.55 0.95 1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.3 0.6 2.2" dir="0 -0.2 -1" directional="false" diffuse="0.7 0.7 0.7"
           castshadow="true"/>
    <light name="fill" pos="1.2 -1.0 1.8" dir="-0.5 0.4 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" class="decor"/>
    <geom name="floor_collision" type="box" size="3 3 0.05" pos="0 0 -0.05" class="static"
          rgba="0 0 0 0" group="3"/>

    <!-- "front" (Fig. 7): from behind the robot's right shoulder, looking along +x, so the
         robot's left (+y) is the image's left; high enough to see both slots past the arm. -->
    <camera name="front" pos="-0.30 -0.40 1.30" xyaxes="0.5039 -0.8638 0 0.6337 0.3697 0.6795" fovy="45"/>
    <camera name="behind" pos="-0.25 0 1.55" xyaxes="0 -1 0 0.8638 0 0.5038" fovy="45"/>
    <camera name="top" pos="0.40 0 1.45" xyaxes="0 -1 0 1 0 0" fovy="45"/>
    <camera name="side" pos="1.35 0.95 1.05" xyaxes="-0.6625 0.7484 -0.0328 -0.3006 -0.2254 0.9267"
            fovy="45"/>

    <!-- The table: a wooden top (the reference slab read by the abstraction), legs, and
         the playing surface of class "surface" laid on it. -->
    <body name="table" pos="0 0 0">
      <geom name="table_top" type="box" pos="0.40 0 0.38" size="0.20 0.30 0.02" material="wood"
            class="decor"/>
      <geom class="decor" type="box" pos="0.23 0.27 0.18" size="0.02 0.02 0.18" material="wood"/>
      <geom class="decor" type="box" pos="0.57 0.27 0.18" size="0.02 0.02 0.18" material="wood"/>
      <geom class="decor" type="box" pos="0.23 -0.27 0.18" size="0.02 0.02 0.18" material="wood"/>
      <geom class="decor" type="box" pos="0.57 -0.27 0.18" size="0.02 0.02 0.18" material="wood"/>
      <geom name="surface_right_rise" class="surface" pos="0.40 -0.250167 0.399336" euler="-0.033321 0 0" size="0.20 0.050028 0.005"/>
      <geom name="surface_catch" class="catch" pos="0.40 -0.170167 0.396669" euler="-0.033321 0 0" size="0.20 0.030017 0.005"/>
      <geom name="surface_right_lip" class="surface" pos="0.40 -0.130167 0.395336" euler="-0.033321 0 0" size="0.20 0.010006 0.005"/>
      <geom name="surface_ramp" class="surface" pos="0.40 -0.004848 0.398502" euler="0.030425 0 0" size="0.20 0.115053 0.005"/>
      <geom name="surface_dimple_in" class="surface" pos="0.40 0.114502 0.401525" euler="-0.099669 0 0" size="0.20 0.005025 0.005"/>
      <geom name="surface_dimple_out" class="surface" pos="0.40 0.135498 0.402525" euler="0.099669 0 0" size="0.20 0.015075 0.005"/>
      <geom name="surface_pit_near" class="surface" pos="0.394502 0.12 0.401525" euler="0 0.099669 0" size="0.005025 0.010 0.005"/>
      <geom name="surface_pit_far" class="surface" pos="0.405498 0.12 0.401525" euler="0 -0.099669 0" size="0.005025 0.010 0.005"/>
      <geom name="surface_pit_rim_near" class="surface" pos="0.295 0.12 0.402" size="0.095 0.010 0.005"/>
      <geom name="surface_pit_rim_far" class="surface" pos="0.505 0.12 0.402" size="0.095 0.010 0.005"/>
      <geom name="surface_shelf" class="surface" pos="0.40 0.225000 0.404000" euler="0.000000 0 0" size="0.20 0.075000 0.005"/>
      <geom name="lane_near" class="static" type="box" pos="0.352 -0.075 0.4045" size="0.003 0.175 0.0045"
            material="rail"/>
      <geom name="lane_far" class="static" type="box" pos="0.448 -0.075 0.4045" size="0.003 0.175 0.0045"
            material="rail"/>
      <geom name="rail_right" class="static" type="box" pos="0.40 -0.295 0.4125" size="0.20 0.005 0.0125"
            material="rail"/>
      <geom class="decor" type="cylinder" pos="0.40 0.12 0.4065" size="0.035 0.0005" material="slot_mark"/>
      <geom class="decor" type="cylinder" pos="0.40 -0.12 0.4005" size="0.035 0.0005" material="slot_mark"/>
      <site name="slot_left" pos="0.40 0.12 0.406" size="0.01" rgba="1 1 1 0"/>
      <site name="slot_right" pos="0.40 -0.12 0.400" size="0.01" rgba="1 1 1 0"/>
    </body>

    <!-- The container for boxes, on the robot's right beside the table. -->
    <body name="container" pos="0.30 -0.43 0">
      <geom class="decor" type="box" pos="0 0 0.105" size="0.08 0.07 0.105" material="wood"/>
      <geom name="container_floor" class="static" type="box" pos="0 0 0.22" size="0.11 0.09 0.01"
            material="container"/>
      <geom class="static" type="box" pos="0.105 0 0.30" size="0.005 0.09 0.07" material="container"/>
      <geom class="static" type="box" pos="-0.105 0 0.30" size="0.005 0.09 0.07" material="container"/>
      <geom class="static" type="box" pos="0 0.085 0.30" size="0.11 0.005 0.07" material="container"/>
      <geom class="static" type="box" pos="0 -0.085 0.30" size="0.11 0.005 0.07" material="container"/>
      <site name="container" type="box" pos="0 0 0.30" size="0.10 0.08 0.07" rgba="0 0 1 0"/>
    </body>

    <!-- The sweeper: a kinematic bar that rises through a slit at the table's right
         edge and sweeps everything off the left edge when a large ball is touched. -->
    <body name="sweeper" mocap="true" pos="0.40 -0.27 0.20">
      <geom name="sweeper" type="box" size="0.205 0.015 0.055" material="sweeper" contype="1"
            conaffinity="1" friction="0.3 0.005 0.0001"/>
    </body>

    <!-- The objects, parked 1 m below the floor until a game places them. -->
    <body name="large_ball_0" pos="-0.5 1.5 -1.0">
      <freejoint name="large_ball_0"/>
      <geom name="large_ball_0" class="ball" size="0.045" mass="1.0" friction="0.8 0.005 0.02"
            material="large_ball"/>
    </body>
    <body name="large_ball_1" pos="-0.8 1.5 -1.0">
      <freejoint name="large_ball_1"/>
      <geom name="large_ball_1" class="ball" size="0.045" mass="1.0" friction="0.8 0.005 0.02"
            material="large_ball"/>
    </body>
    <body name="box_0" pos="-1.1 1.5 -1.0">
      <freejoint name="box_0"/>
      <geom name="box_0" class="box" size="0.025 0.025 0.025" mass="0.5" material="box"/>
    </body>
    <body name="box_1" pos="-1.4 1.5 -1.0">
      <freejoint name="box_1"/>
      <geom name="box_1" class="box" size="0.025 0.025 0.025" mass="0.5" material="box"/>
    </body>
    <body name="small_ball_0" pos="-1.7 1.5 -1.0">
      <freejoint name="small_ball_0"/>
      <geom name="small_ball_0" class="ball" priority="2" size="0.02" mass="0.03" friction="0.8 0.002 0.0002"
            material="small_ball"/>
    </body>
    <body name="small_ball_1" pos="-2.0 1.5 -1.0">
      <freejoint name="small_ball_1"/>
      <geom name="small_ball_1" class="ball" priority="2" size="0.02" mass="0.03" friction="0.8 0.002 0.0002"
            material="small_ball"/>
    </body>
  </worldbody>

  <!-- Finger x ball contacts: low friction, so a gripper cannot hold a ball and a
       kick does not jam a ball against the table. -->
  <contact>
    <pair geom1="finger_left" geom2="large_ball_0" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_left" geom2="large_ball_1" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_left" geom2="small_ball_0" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_left" geom2="small_ball_1" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_right" geom2="large_ball_0" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_right" geom2="large_ball_1" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_right" geom2="small_ball_0" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <pair geom1="finger_right" geom2="small_ball_1" condim="3" friction="0.05 0.05 0.001 0.0001 0.0001"/>
    <!-- Small x large ball: slippery, without rolling friction, so a small ball that
         stops against a large ball rolls back down the ramp. -->
    <pair geom1="small_ball_0" geom2="large_ball_0" condim="3" friction="0.1 0.1 0.001 0.0001 0.0001"/>
    <pair geom1="small_ball_0" geom2="large_ball_1" condim="3" friction="0.1 0.1 0.001 0.0001 0.0001"/>
    <pair geom1="small_ball_1" geom2="large_ball_0" condim="3" friction="0.1 0.1 0.001 0.0001 0.0001"/>
    <pair geom1="small_ball_1" geom2="large_ball_1" condim="3" friction="0.1 0.1 0.001 0.0001 0.0001"/>
    <exclude body1="small_ball_0" body2="large_ball_0"/>
    <exclude body1="small_ball_0" body2="large_ball_1"/>
    <exclude body1="small_ball_1" body2="large_ball_0"/>
    <exclude body1="small_ball_1" body2="large_ball_1"/>
  </contact>
</mujoco>
