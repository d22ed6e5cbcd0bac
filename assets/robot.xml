<!--
  A five-joint arm with a two-finger parallel gripper, after the table-top arms of
  mujoco_menagerie.  The arm stands on a pedestal; joint 1 turns it about the
  vertical, joints 2-4 pitch it in its vertical plane, joint 5 rolls the hand about
  its own axis, and the two fingers slide along the hand's y axis.

  With all joints at zero the arm points straight up.  A hand pointing down admits
  closed-form inverse kinematics (lor_sim/sim/robot.py).  Link lengths: shoulder
  0.20 m above the turret, upper arm 0.30 m, forearm 0.30 m, wrist to fingertips
  0.16 m.  The links are gravity-compensated, so the actuators carry only payloads
  and contacts.

  The fingers are 60 mm wide along the hand's x axis (across the kick's path), so a
  kick strikes a ball off the slot centre with a flat face; the fingertip touch sites
  cover that width.  They open to 70 mm from the hand's axis each (a 140 mm gap, for
  a box up to 40 mm off a slot centre) and close against a stop 22 mm from it, wider
  than a small ball; the gripper servo squeezes with up to 20 N.

  Finger contacts: the finger geoms collide with boxes through the contype/
  conaffinity bits; their contacts with balls are the explicit low-friction pairs
  of scene.xml.
-->
<mujoco model="arm5">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="arm5">
      <joint damping="0.2" armature="0.01"/>
      <position kp="300" kv="8" forcerange="-40 40"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom contype="2" conaffinity="0" group="3" density="0"/>
      </default>
      <default class="finger">
        <joint type="slide" axis="0 1 0" damping="2" armature="0.005"/>
        <geom type="box" contype="2" conaffinity="0" friction="1.0 0.01 0.0001"
              solref="0.004 1" material="finger" mass="0.02"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="arm_white" rgba="0.92 0.92 0.90 1"/>
    <material name="arm_dark" rgba="0.18 0.19 0.21 1"/>
    <material name="arm_accent" rgba="0.95 0.45 0.10 1"/>
    <material name="finger" rgba="0.25 0.26 0.28 1"/>
  </asset>

  <worldbody>
    <body name="pedestal" pos="0 0 0" childclass="arm5">
      <geom class="visual" type="cylinder" size="0.08 0.2" pos="0 0 0.2" material="arm_dark"/>
      <body name="turret" pos="0 0 0.40" gravcomp="1">
        <joint name="joint1" axis="0 0 1" range="-3.1 3.1"/>
        <inertial pos="0 0 0.08" mass="1.0" diaginertia="0.004 0.004 0.003"/>
        <geom class="visual" type="cylinder" size="0.07 0.05" pos="0 0 0.05" material="arm_white"/>
        <geom class="visual" type="cylinder" size="0.045 0.055" pos="0 0 0.2" euler="1.5708 0 0"
              material="arm_accent"/>
        <geom class="visual" size="0.04" fromto="0 0 0.08 0 0 0.2" material="arm_white"/>
        <body name="upper_arm" pos="0 0 0.20" gravcomp="1">
          <joint name="joint2" axis="0 1 0" range="-1.2 2.2"/>
          <inertial pos="0 0 0.15" mass="0.3" diaginertia="0.0025 0.0025 0.0002"/>
          <geom class="visual" size="0.035" fromto="0 0 0 0 0 0.3" material="arm_white"/>
          <body name="forearm" pos="0 0 0.30" gravcomp="1">
            <joint name="joint3" axis="0 1 0" range="-0.3 2.9"/>
            <inertial pos="0 0 0.15" mass="0.2" diaginertia="0.0016 0.0016 0.0001"/>
            <geom class="visual" type="cylinder" size="0.038 0.04" euler="1.5708 0 0"
                  material="arm_accent"/>
            <geom class="visual" size="0.028" fromto="0 0 0 0 0 0.3" material="arm_white"/>
            <body name="wrist" pos="0 0 0.30" gravcomp="1">
              <joint name="joint4" axis="0 1 0" range="-1.0 3.3"/>
              <inertial pos="0 0 0.03" mass="0.1" diaginertia="0.0001 0.0001 0.0001"/>
              <geom class="visual" type="cylinder" size="0.03 0.032" euler="1.5708 0 0"
                    material="arm_accent"/>
              <geom class="visual" size="0.022" fromto="0 0 0 0 0 0.05" material="arm_dark"/>
              <body name="hand" pos="0 0 0.06" gravcomp="1">
                <joint name="joint5" axis="0 0 1" range="-3.1 3.1"/>
                <inertial pos="0 0 0.02" mass="0.1" diaginertia="0.0001 0.0001 0.0001"/>
                <geom name="palm" class="collision" type="box" size="0.02 0.07 0.012"
                      pos="0 0 0.03"/>
                <geom class="visual" type="box" size="0.022 0.072 0.013" pos="0 0 0.03"
                      material="arm_dark"/>
                <site name="grip" pos="0 0 0.10" size="0.006" rgba="1 0 0 0"/>
                <body name="finger_left" pos="0 0 0.04" gravcomp="1">
                  <joint name="finger_left" class="finger" range="0.022 0.070"/>
                  <geom name="finger_left" class="finger" size="0.030 0.006 0.03" pos="0 0.006 0.03"/>
                  <site name="fingertip_left" type="box" pos="0 0.006 0.058" size="0.033 0.009 0.006"
                        rgba="0 1 0 0"/>
                </body>
                <body name="finger_right" pos="0 0 0.04" gravcomp="1">
                  <joint name="finger_right" class="finger" range="-0.070 -0.022"/>
                  <geom name="finger_right" class="finger" size="0.030 0.006 0.03" pos="0 -0.006 0.03"/>
                  <site name="fingertip_right" type="box" pos="0 -0.006 0.058" size="0.033 0.009 0.006"
                        rgba="0 1 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <joint joint1="finger_left" joint2="finger_right" polycoef="0 -1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <position class="arm5" name="joint1" joint="joint1" ctrlrange="-3.1 3.1" kp="400" kv="12"
              forcerange="-1.5 1.5"/>
    <position class="arm5" name="joint2" joint="joint2" ctrlrange="-1.2 2.2"/>
    <position class="arm5" name="joint3" joint="joint3" ctrlrange="-0.3 2.9"/>
    <position class="arm5" name="joint4" joint="joint4" ctrlrange="-1.0 3.3" kp="100" kv="2"/>
    <position class="arm5" name="joint5" joint="joint5" ctrlrange="-3.1 3.1" kp="20" kv="0.5"/>
    <position class="arm5" name="gripper" joint="finger_left" ctrlrange="0.005 0.070" kp="1000" kv="20"
              forcerange="-20 20"/>
  </actuator>

  <sensor>
    <touch name="fingertip_left" site="fingertip_left"/>
    <touch name="fingertip_right" site="fingertip_right"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0.01 1.7 1.43 0 0.022 -0.022" ctrl="0 0.01 1.7 1.43 0 0.022"/>
  </keyframe>
</mujoco>
