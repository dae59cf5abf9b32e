<!--
  tests/data/diffdrive_com_heavy_2i.xml: tests/data/diffdrive_com_heavy.xml with twice the yaw
  inertia too: models/diffdrive.xml with twice its mass and twice its yaw inertia about the axle,
  and its centre of mass ahead of the axle (issue 29 item 7; docs/derivation.md section 13). Everything
  else (wheels, contacts, motors, names, timestep) is models/diffdrive.xml's.

  Inertia (explicit <inertial>; inertiafromgeom="false")
    chassis 19.0 kg, CoM at x = 0.2 * 20 / 19 = 0.2105263158 m (ahead of the axle midpoint).
    wheels  0.5 kg each, as in diffdrive.xml (at x = 0).
    => total mass 20.0 kg (twice the shipped 10 kg), whole-robot CoM 0.2 m ahead of the axle
       (first moment m d = 19 x 0.2105263158 = 20 x 0.2 = 4.0 kg m).
    => yaw inertia about the axle midpoint 10.0 kg m^2 (twice the shipped 5.0):
       chassis I_c,z = 10 - 19 (0.2105263158^2) - 2 (0.0013166667 + 0.5 (0.25^2))
                     = 10 - 0.8421052632 - 0.0651333333 = 9.0927614035 kg m^2;
       I_c,x = I_c,y = 2.5 x 19 / 9 = 5.2777777778 kg m^2 (diffdrive's, scaled with the mass).
    => reduced model: M_eff = 20 + 2 (0.0025) / 0.01 = 20.5 kg,
       I_eff = 10 + 2 (0.0025)(0.0625) / 0.01 = 10.03125 kg m^2, and the C(x2) term of
       docs/derivation.md section 13 with m d = 4.0 kg m (torque_controller.com_offset_m = 0.2
       gives the controller M_hat x 0.2, 4.1 kg m once M_hat = M_eff).
  Casters: the front caster is moved from x = 0.2 to x = 0.4 m, so that the chassis CoM
  (0.21 m) is inside the support polygon of the wheels and casters.
-->
<mujoco model="nhtrack_diffdrive_com_heavy_2i">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81" cone="elliptic"/>

  <size njmax="200" nconmax="50"/>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.3 0.4 0.5"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="50 50 0.1" material="grid"
          condim="3" friction="1 0.005 0.0001"/>

    <body name="chassis" pos="0 0 0.1">
      <freejoint name="chassis_root"/>
      <inertial pos="0.2105263158 0 0" mass="19.0" diaginertia="5.2777777778 5.2777777778 9.0927614035"/>

      <!-- visual only -->
      <geom name="chassis_visual" type="box" size="0.2 0.18 0.04" pos="0 0 0.03"
            contype="0" conaffinity="0" group="1" rgba="0.8 0.5 0.2 1"/>

      <!-- frictionless casters; sphere bottoms at floor level when the chassis is at z = 0.1 -->
      <geom name="caster_front" type="sphere" size="0.02" pos="0.4 0 -0.08"
            condim="1" friction="0 0 0" priority="1" solref="0.05 1" rgba="0.6 0.6 0.6 1"/>
      <geom name="caster_rear" type="sphere" size="0.02" pos="-0.2 0 -0.08"
            condim="1" friction="0 0 0" priority="1" solref="0.05 1" rgba="0.6 0.6 0.6 1"/>

      <body name="left_wheel" pos="0 0.25 0">
        <joint name="left_wheel_joint" type="hinge" axis="0 1 0" damping="0" armature="0"/>
        <inertial pos="0 0 0" mass="0.5" diaginertia="0.0013166667 0.0025 0.0013166667"/>
        <geom name="left_wheel_geom" type="cylinder" size="0.1 0.0005" zaxis="0 1 0"
              condim="3" friction="1 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
        <geom name="left_wheel_visual" type="cylinder" size="0.1 0.02" zaxis="0 1 0"
              contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1"/>
      </body>

      <body name="right_wheel" pos="0 -0.25 0">
        <joint name="right_wheel_joint" type="hinge" axis="0 1 0" damping="0" armature="0"/>
        <inertial pos="0 0 0" mass="0.5" diaginertia="0.0013166667 0.0025 0.0013166667"/>
        <geom name="right_wheel_geom" type="cylinder" size="0.1 0.0005" zaxis="0 1 0"
              condim="3" friction="1 0.005 0.0001" rgba="0.1 0.1 0.1 1"/>
        <geom name="right_wheel_visual" type="cylinder" size="0.1 0.02" zaxis="0 1 0"
              contype="0" conaffinity="0" group="1" rgba="0.1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="right_motor" joint="right_wheel_joint" gear="1"
           ctrllimited="true" ctrlrange="-3 3" forcelimited="true" forcerange="-3 3"/>
    <motor name="left_motor" joint="left_wheel_joint" gear="1"
           ctrllimited="true" ctrlrange="-3 3" forcelimited="true" forcerange="-3 3"/>
  </actuator>
</mujoco>
