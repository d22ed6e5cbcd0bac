<!--
  The recycling game of the paper's Fig. 2: the arm of robot.xml behind a table
  with two slots, a container for boxes on the robot's right, a sweeper that clears
  the table, and two of each object (large ball B, box c, small ball b).

  Frame: the robot stands at the origin facing +x; its left is +y.  The table top
  (geom `table_top`, a box whose top face is at z = 0.40) spans x 0.20..0.60 and
  y -0.30..0.30.  Sites `slot_left` (y = +0.12) and `slot_right` (y = -0.12) mark the
  slot centres on the playing surface.

  The playing surface is laid on the table top, nowhere more than 7 mm above it; it
  is generated from its design by scripts/table_surface.py (slopes, lengths and why
  are there).  Both slots are shallow inverted pyramids that roll a small ball placed
  up to about 23 mm off the centre back onto a pad of thick felt at the centre
  (class "pad", rolling friction 2 mm, contact priority over the objects), which
  takes its last speed:
    * the right slot is the bottom of a V across y: its right arm rises to the rail
      steepening to 6 degrees over a strip of felt (class "catch", rolling friction
      1.2 mm) 15-45 mm right of the centre: a ball rolling back from a blocked kick
      runs up it, loses its speed there and rolls back onto the pad;
    * from it a 1-degree ramp rises leftwards, steepening to 4 degrees over the last
      12 mm before a crest 23 mm right of the left slot centre;
    * the left slot is 0.5 mm below the crest, with walls that rise 1.5 mm (left) and
      2.2 mm (along x), so the ball struck by a blocked kick stays in it;
    * left of it a shelf runs down at 1 degree to the table's left edge, where balls
      kicked to the left fall off onto the floor.
  A ball kicked leftwards from the right slot must climb the ramp; if an object sits
  in the left slot the ball stops against it below the crest and rolls back down into
  the right slot (the blocked kick of the paper's section 5).  A rail along the right
  edge keeps returning balls on the table, and two 6 mm lane rails along y (47 mm
  either side of the slots' centre line, over the right arm and the ramp) keep a
  ball deflected by an off-centre collision in line with the slots.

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
      <default class="pad">
        <geom type="box" material="felt" priority="3" condim="6" friction="0.8 0.005 0.002"/>
      </default>
      <default class="catch">
        <geom type="box" material="catch" priority="3" condim="6" friction="1.0 0.005 0.0012"/>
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
        <geom type="box" priority="1" conaffinity="3" condim="3" friction="1.0 0.005 0.0001"/>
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
      <!-- BEGIN playing surface: generated by scripts/table_surface.py, do not edit by hand -->
      <geom name="surface_right_rise" class="surface" pos="0.4 -0.232666 0.400893" euler="-0.033161 0 0" size="0.2 0.067537 0.005"/>
      <geom name="surface_catch" class="catch" pos="0.4 -0.150523 0.397102" euler="-0.10472 0 0" size="0.2 0.015083 0.005"/>
      <geom name="surface_right_lip" class="surface" pos="0.4 -0.127666 0.395252" euler="-0.033161 0 0" size="0.2 0.007504 0.005"/>
      <geom name="surface_right_far" class="surface" pos="0.421605 -0.12 0.395451" euler="0 -0.020944 0" size="0.023505 0.045 0.005"/>
      <geom name="surface_right_near" class="surface" pos="0.378395 -0.12 0.395451" euler="0 0.020944 0" size="0.023505 0.045 0.005"/>
      <geom name="surface_right_pad" class="pad" pos="0.4 -0.12 0.39815" size="0.005 0.005 0.002"/>
      <geom name="surface_ramp" class="surface" pos="0.4 -0.017413 0.39679" euler="0.017453 0 0" size="0.2 0.102516 0.005"/>
      <geom name="surface_step" class="surface" pos="0.4 0.091349 0.39901" euler="0.069813 0 0" size="0.2 0.006015 0.005"/>
      <geom name="surface_basin_right" class="surface" pos="0.4 0.109395 0.399157" euler="-0.020944 0 0" size="0.045 0.012503 0.005"/>
      <geom name="surface_basin_left" class="surface" pos="0.4 0.134105 0.39923" euler="0.020944 0 0" size="0.045 0.016004 0.005"/>
      <geom name="surface_basin_left_wall" class="surface" pos="0.4 0.156805 0.399971" euler="0.061087 0 0" size="0.045 0.008516 0.005"/>
      <geom name="surface_basin_far" class="surface" pos="0.414105 0.131 0.39923" euler="0 -0.020944 0" size="0.016004 0.034 0.005"/>
      <geom name="surface_basin_near" class="surface" pos="0.385895 0.131 0.39923" euler="0 0.020944 0" size="0.016004 0.034 0.005"/>
      <geom name="surface_basin_far_wall" class="surface" pos="0.437023 0.131 0.400275" euler="0 -0.10472 0" size="0.008547 0.034 0.005"/>
      <geom name="surface_basin_near_wall" class="surface" pos="0.362977 0.131 0.400275" euler="0 0.10472 0" size="0.008547 0.034 0.005"/>
      <geom name="surface_left_pad" class="pad" pos="0.4 0.12 0.402086" size="0.005 0.005 0.002"/>
      <geom name="surface_rim_near" class="surface" pos="0.2775 0.131 0.401141" euler="0 0 0" size="0.0775 0.034 0.005"/>
      <geom name="surface_rim_far" class="surface" pos="0.5225 0.131 0.401141" euler="0 0 0" size="0.0775 0.034 0.005"/>
      <geom name="surface_shelf" class="surface" pos="0.4 0.232413 0.399304" euler="-0.017453 0 0" size="0.2 0.06751 0.005"/>
      <geom name="lane_near_right" class="static" pos="0.35 -0.182699 0.404235" euler="-0.033161 0 0" size="0.003 0.01751 0.006" type="box" material="rail"/>
      <geom name="lane_near_catch" class="static" pos="0.35 -0.150627 0.402107" euler="-0.10472 0 0" size="0.003 0.015083 0.006" type="box" material="rail"/>
      <geom name="lane_near_lip" class="static" pos="0.35 -0.127699 0.400252" euler="-0.033161 0 0" size="0.003 0.007504 0.006" type="box" material="rail"/>
      <geom name="lane_near" class="static" pos="0.35 -0.024895 0.401659" euler="0.017453 0 0" size="0.003 0.095014 0.006" type="box" material="rail"/>
      <geom name="lane_far_right" class="static" pos="0.45 -0.182699 0.404235" euler="-0.033161 0 0" size="0.003 0.01751 0.006" type="box" material="rail"/>
      <geom name="lane_far_catch" class="static" pos="0.45 -0.150627 0.402107" euler="-0.10472 0 0" size="0.003 0.015083 0.006" type="box" material="rail"/>
      <geom name="lane_far_lip" class="static" pos="0.45 -0.127699 0.400252" euler="-0.033161 0 0" size="0.003 0.007504 0.006" type="box" material="rail"/>
      <geom name="lane_far" class="static" pos="0.45 -0.024895 0.401659" euler="0.017453 0 0" size="0.003 0.095014 0.006" type="box" material="rail"/>
      <geom name="rail_right" class="static" type="box" pos="0.4 -0.295 0.4125" size="0.2 0.005 0.0125" material="rail"/>
      <geom class="decor" type="cylinder" pos="0.4 0.12 0.404536" size="0.025 0.0005" material="slot_mark"/>
      <geom class="decor" type="cylinder" pos="0.4 -0.12 0.4006" size="0.025 0.0005" material="slot_mark"/>
      <site name="slot_left" pos="0.4 0.12 0.403936" size="0.01" rgba="1 1 1 0"/>
      <site name="slot_right" pos="0.4 -0.12 0.4" size="0.01" rgba="1 1 1 0"/>
      <!-- END playing surface -->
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
      <geom name="large_ball_0" class="ball" size="0.045" mass="1.5" friction="0.8 0.005 0.03"
            material="large_ball"/>
    </body>
    <body name="large_ball_1" pos="-0.8 1.5 -1.0">
      <freejoint name="large_ball_1"/>
      <geom name="large_ball_1" class="ball" size="0.045" mass="1.5" friction="0.8 0.005 0.03"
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
    <!-- Small ball x box: a rubber ball bounces off a box (restitution about 0.5), so a
         ball stopped by a box after a blocked kick rolls back down the ramp. -->
    <pair geom1="small_ball_0" geom2="box_0" condim="6" friction="0.8 0.8 0.002 0.0002 0.0002"
          solref="0.01 0.2"/>
    <pair geom1="small_ball_0" geom2="box_1" condim="6" friction="0.8 0.8 0.002 0.0002 0.0002"
          solref="0.01 0.2"/>
    <pair geom1="small_ball_1" geom2="box_0" condim="6" friction="0.8 0.8 0.002 0.0002 0.0002"
          solref="0.01 0.2"/>
    <pair geom1="small_ball_1" geom2="box_1" condim="6" friction="0.8 0.8 0.002 0.0002 0.0002"
          solref="0.01 0.2"/>
    <exclude body1="small_ball_0" body2="box_0"/>
    <exclude body1="small_ball_0" body2="box_1"/>
    <exclude body1="small_ball_1" body2="box_0"/>
    <exclude body1="small_ball_1" body2="box_1"/>
  </contact>
</mujoco>
