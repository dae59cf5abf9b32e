<!--
  nhtrack: differential-drive robot, MJCF for MuJoCo 2.2.2.
  Notes for the C++ plant are in docs/mujoco_notes.md.

  Frames and signs
    * Body `chassis` (freejoint `chassis_root`). Its frame origin is the midpoint of the wheel
      axle, 0.1 m (= r) above the floor; x forward, y left, z up. When the robot is level the
      body-frame forward speed is v and the body-frame z angular rate is w.
    * Wheels: r = 0.1 m. Centres at y = +0.25 (left) and y = -0.25 (right), so R = 0.25 m.
    * Both hinge axes are +y in the chassis frame. Spinning a wheel about +y rolls it toward +x.
      So positive torque on both wheels drives the robot forward (+x), and right torque minus
      left torque > 0 turns it counter-clockwise (+z yaw).
    * Actuators in this order: ctrl[0] = `right_motor`, ctrl[1] = `left_motor`. Both are torque
      motors, gear 1, with ctrl and force limited to +-3 N m. This limit is set by traction: with
      friction 1.0 the wheels start to spin in a straight-line launch somewhere between 3.0 and
      3.5 N m per wheel, because weight shifts onto the rear caster. At +-5 N m the wheels would
      spin out. To get +-5 anyway, change the four numbers below.

  Inertia (explicit <inertial>; inertiafromgeom="false", so geoms add no mass)
    chassis 9.0 kg. CoM at the frame origin (the axle midpoint).
            principal inertia (2.5, 2.5, 4.9348666667) kg m^2, aligned with the body frame.
    wheel   0.5 kg each, as a solid cylinder with r = 0.1 and width 0.04:
            I_axis = 0.0025 and I_diam = 0.0013166667 kg m^2.
    => total mass 10.0 kg. Total yaw inertia about the axle midpoint is 5.0 kg m^2.
    => reduced model: M_eff = 10.5 kg, I_eff = 5.03125 kg m^2 (derivation in the notes).

  Contacts
    * The wheel collision geom is a cylinder of radius 0.1 m and total width 1 mm, with condim 3
      and sliding friction 1.0. MuJoCo's plane-cylinder collision puts contact points on both
      rims. On a wide cylinder those two points fight each other while the robot yaws (a scrub
      torque). Using a 1 mm wide collider keeps this effect below about 0.1 % of yaw accel.
      The 40 mm wide `*_wheel_visual` cylinders are for display only (no contacts, no mass).
    * Casters: frictionless spheres (condim 1, friction 0). priority="1" makes their condim,
      friction and solref win over the floor's. The softer solref (0.05 s) leaves only about
      4 N on each caster at rest, so the wheels carry about 92 % of the weight (traction).
    * Elliptic friction cone (less creep/slip than pyramidal near the friction limit).
  Integrator: semi-implicit Euler at dt = 1 ms (the reason is in docs/mujoco_notes.md).
-->
<mujoco model="nhtrack_diffdrive">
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
      <inertial pos="0 0 0" mass="9.0" diaginertia="2.5 2.5 4.9348666667"/>

      <!-- visual only -->
      <geom name="chassis_visual" type="box" size="0.2 0.18 0.04" pos="0 0 0.03"
            contype="0" conaffinity="0" group="1" rgba="0.8 0.5 0.2 1"/>

      <!-- frictionless casters; sphere bottoms at floor level when the chassis is at z = 0.1 -->
      <geom name="caster_front" type="sphere" size="0.02" pos="0.2 0 -0.08"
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
