<!-- models/tug.xml with the chassis centre of mass 0.15 m ahead of the axle instead of 0.05 m (m_c d = 3.3 kg m, 3 x the tug), same mass and the same yaw inertia about the axle (I_c,z 0.59125 = 1.03125 + 22 (0.05^2 - 0.15^2)); issue 18 item 4, docs/derivation.md section 13. -->
<!--
  nhtrack: a second differential-drive robot ("tug"), MJCF for MuJoCo 2.2.2. It differs from
  models/diffdrive.xml in mass, inertia, centre-of-mass offset, wheel damping, armature, motor
  limits and every body/actuator name, and keeps its wheel geometry (r = 0.1 m, R = 0.25 m), so
  that a scenario drives it with only plant.* keys changed:
    plant: {type: mujoco, model: models/tug.xml, chassis_body: tug_base,
            right_actuator: tug_drive_right, left_actuator: tug_drive_left}

  Frames and signs: as in diffdrive.xml. Body `tug_base` (freejoint `tug_root`) has its frame
  origin at the axle midpoint, 0.1 m above the floor; x forward, y left, z up. Hinge axes +y;
  positive torque on both wheels drives forward, right minus left > 0 turns counter-clockwise.

  Inertia (explicit <inertial>; inertiafromgeom="false")
    tug_base  22.0 kg, CoM at (0.05, 0, 0.03) m: 5 cm AHEAD of the axle and 3 cm above it.
              principal inertia (0.4125, 0.70125, 1.03125) kg m^2 about the CoM, aligned with
              the body (a 0.6 x 0.45 x 0.15 m box: m/12 (b^2 + c^2) and so on).
    wheels    1.0 kg each, a solid cylinder r = 0.1, width 0.05: I_axis = m r^2 / 2 = 0.005,
              I_diam = m (3 r^2 + w^2) / 12 = 0.00270833333 kg m^2; joint armature 0.002 kg m^2
              (motor rotor), so the spin inertia seen by the reduced model is 0.007 kg m^2.
    Reduced model, by hand (docs/mujoco_notes.md (b); tests/test_mujoco_plant.cpp checks it):
      total mass m = 22 + 2 = 24 kg
      M_eff = m + 2 I_a / r^2 = 24 + 2 (0.007) / 0.01 = 25.4 kg
      I_z   = 1.03125 + 22 (0.05^2) + 2 (0.00270833333 + 1.0 (0.25^2)) = 1.21666666667 kg m^2
      I_eff = I_z + 2 I_a R^2 / r^2 = 1.21666666667 + 2 (0.007)(0.0625) / 0.01 = 1.30416666667
    The CoM offset d = 0.05 m of the chassis gives the reduced model the extra terms
    -m_c d w^2 (forward) and +m_c d v w (yaw), m_c d = 1.1 kg m, which the paper's model omits.

  Damping: asymmetric viscous wheel damping, right 0.03 and left 0.08 N m s/rad (a dragging
  left bearing). Not part of the reduced model: the adaptive law and the disturbance model have
  to cope with it.

  Motors: torque motors, gear 1, ctrl and force limited to +-6 N m. Traction: each wheel carries
  about 110 N, so with friction 1.0 the tyre can pass about 11 N m before it slips.

  Contacts: as in diffdrive.xml (1 mm wide collision cylinders, frictionless casters with a
  softer solref so that the wheels carry most of the weight, elliptic cone). Euler at 1 ms.
-->
<mujoco model="nhtrack_tug">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81" cone="elliptic"/>

  <size njmax="200" nconmax="50"/>

  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="ground" type="plane" size="50 50 0.1" rgba="0.35 0.4 0.35 1"
          condim="3" friction="1 0.005 0.0001"/>

    <body name="tug_base" pos="0 0 0.1">
      <freejoint name="tug_root"/>
      <inertial pos="0.15 0 0.03" mass="22.0" diaginertia="0.4125 0.70125 0.59125"/>

      <geom name="tug_shell" type="box" size="0.3 0.225 0.075" pos="0.05 0 0.04"
            contype="0" conaffinity="0" group="1" rgba="0.2 0.45 0.7 1"/>

      <geom name="tug_caster_front" type="sphere" size="0.02" pos="0.25 0 -0.08"
            condim="1" friction="0 0 0" priority="1" solref="0.05 1" rgba="0.6 0.6 0.6 1"/>
      <geom name="tug_caster_rear" type="sphere" size="0.02" pos="-0.25 0 -0.08"
            condim="1" friction="0 0 0" priority="1" solref="0.05 1" rgba="0.6 0.6 0.6 1"/>

      <body name="tug_wheel_l" pos="0 0.25 0">
        <joint name="tug_axle_l" type="hinge" axis="0 1 0" damping="0.08" armature="0.002"/>
        <inertial pos="0 0 0" mass="1.0" diaginertia="0.00270833333 0.005 0.00270833333"/>
        <geom name="tug_tyre_l" type="cylinder" size="0.1 0.0005" zaxis="0 1 0"
              condim="3" friction="1 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
        <geom name="tug_tyre_l_visual" type="cylinder" size="0.1 0.025" zaxis="0 1 0"
              contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1"/>
      </body>

      <body name="tug_wheel_r" pos="0 -0.25 0">
        <joint name="tug_axle_r" type="hinge" axis="0 1 0" damping="0.03" armature="0.002"/>
        <inertial pos="0 0 0" mass="1.0" diaginertia="0.00270833333 0.005 0.00270833333"/>
        <geom name="tug_tyre_r" type="cylinder" size="0.1 0.0005" zaxis="0 1 0"
              condim="3" friction="1 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
        <geom name="tug_tyre_r_visual" type="cylinder" size="0.1 0.025" zaxis="0 1 0"
              contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="tug_drive_right" joint="tug_axle_r" gear="1"
           ctrllimited="true" ctrlrange="-6 6" forcelimited="true" forcerange="-6 6"/>
    <motor name="tug_drive_left" joint="tug_axle_l" gear="1"
           ctrllimited="true" ctrlrange="-6 6" forcelimited="true" forcerange="-6 6"/>
  </actuator>
</mujoco>
