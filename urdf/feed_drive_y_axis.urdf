<?xml version="1.0"?>
<!--
  Y axis of the X-Y table of examples/embed_in_machine.rs (paper 004): the default drive
  (feed_drive.urdf, below) with two changes, both marked [Y]:
  * the frame ("base") is a 15 kg saddle that rides on the X table instead of an 80 kg machine
    bed (assumed: a welded steel saddle carrying the rails, the bearing blocks and the motor of a
    drive this size); its inertia is the bed's scaled by 15/80. Its mass does enter the
    dynamics here: it is part of the X drive's payload (FeedDrive::mounted_mass);
  * the workpiece payload (payload-mass, the 10 kg block below) is on: the example puts that
    block on the Y table as a Rapier body and compensates it (SimOptions::compensate_payload).
  Everything else is the default drive.

  Default feed drive of feeddrive: the single-axis ball-screw drive of
  paper 000 (../shared/papers/000_7d9a046e8a6ed4fa.txt), Table 1, which cites the test bed of
  Okwudire & Altintas, J. Mech. Des. 131(7) 071002, 2009.

  Frames: screw axis = x, x = 0 at the thrust bearing (motor side), z up, SI units.
  The standard URDF part (links, joints, inertials, geometry) is read by any URDF tool; the
  <feed_drive> element at the end holds the flexible screw and the interface elements and is
  ignored by other tools (as they ignore <gazebo>).

  Values from Table 1 are marked [T1]; every other value is an assumption, stated next to it.
-->
<robot name="feed_drive_y_axis">

  <!-- [Y] Saddle: carried by the X table (15 kg, inertia of the bed scaled by 15/80). -->
  <link name="base">
    <inertial>
      <origin xyz="0.25 0 -0.05" rpy="0 0 0"/>
      <mass value="15.0"/>
      <inertia ixx="0.1125" ixy="0" ixz="0" iyy="0.375" iyz="0" izz="0.46875"/>
    </inertial>
    <visual>
      <geometry><mesh filename="../meshes/base_frame.obj"/></geometry>
    </visual>
    <visual>
      <geometry><mesh filename="../meshes/motor.obj"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.25 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.82 0.28 0.02"/></geometry>
    </collision>
  </link>

  <!-- Motor rotor [T1: 9.65e-5 kg m^2]; the shaft stub is part of it. Behind the thrust bearing. -->
  <link name="motor_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="9.65e-5" ixy="0" ixz="0" iyy="1.5e-3" iyz="0" izz="1.5e-3"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.02" length="0.1"/></geometry>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
    </visual>
  </link>

  <!-- Encoder rotor [T1: 8.5e-5 kg m^2], fixed to the motor rotor: merged with it on loading. -->
  <link name="encoder_rotor">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="8.5e-5" ixy="0" ixz="0" iyy="2.0e-4" iyz="0" izz="2.0e-4"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.025" length="0.01"/></geometry>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
    </visual>
  </link>

  <!-- Ball screw as a rigid body for URDF tools. Its mass here is rho*pi/4*d^2*L with the nominal
       diameter (7850 * 3.1416e-4 * 0.6 = 1.48 kg); feeddrive replaces it by the flexible screw
       built from <feed_drive><screw>. -->
  <link name="screw">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="1.48"/>
      <inertia ixx="7.4e-5" ixy="0" ixz="0" iyy="0.0444" iyz="0" izz="0.0444"/>
    </inertial>
    <visual>
      <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.6"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.6"/></geometry>
    </collision>
  </link>

  <!-- Table. Table 1 gives 20 kg of moving mass [T1]; split (assumed) as table plate 16 kg,
       nut 2 kg, four carriages 0.5 kg each. The table frame's origin is the nut centre on the
       screw axis, so the prismatic joint value is the table position x_t. -->
  <link name="table">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="16.0"/>
      <inertia ixx="0.0845" ixy="0" ixz="0" iyy="0.0545" iyz="0" izz="0.1365"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.2 0.25 0.03"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.2 0.25 0.03"/></geometry>
    </collision>
  </link>

  <link name="nut">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="6.0e-4" ixy="0" ixz="0" iyy="9.0e-4" iyz="0" izz="9.0e-4"/>
    </inertial>
    <visual><geometry><mesh filename="../meshes/nut.obj"/></geometry></visual>
    <collision><geometry><mesh filename="../meshes/nut.obj"/></geometry></collision>
  </link>

  <link name="carriage_1">
    <inertial><mass value="0.5"/><inertia ixx="7e-5" ixy="0" ixz="0" iyy="2.3e-4" iyz="0" izz="2.5e-4"/></inertial>
    <visual><geometry><mesh filename="../meshes/carriage.obj"/></geometry></visual>
    <collision><geometry><box size="0.07 0.034 0.024"/></geometry></collision>
  </link>
  <link name="carriage_2">
    <inertial><mass value="0.5"/><inertia ixx="7e-5" ixy="0" ixz="0" iyy="2.3e-4" iyz="0" izz="2.5e-4"/></inertial>
    <visual><geometry><mesh filename="../meshes/carriage.obj"/></geometry></visual>
    <collision><geometry><box size="0.07 0.034 0.024"/></geometry></collision>
  </link>
  <link name="carriage_3">
    <inertial><mass value="0.5"/><inertia ixx="7e-5" ixy="0" ixz="0" iyy="2.3e-4" iyz="0" izz="2.5e-4"/></inertial>
    <visual><geometry><mesh filename="../meshes/carriage.obj"/></geometry></visual>
    <collision><geometry><box size="0.07 0.034 0.024"/></geometry></collision>
  </link>
  <link name="carriage_4">
    <inertial><mass value="0.5"/><inertia ixx="7e-5" ixy="0" ixz="0" iyy="2.3e-4" iyz="0" izz="2.5e-4"/></inertial>
    <visual><geometry><mesh filename="../meshes/carriage.obj"/></geometry></visual>
    <collision><geometry><box size="0.07 0.034 0.024"/></geometry></collision>
  </link>

  <!-- Motor axis: 80 mm behind the thrust bearing (assumed). -->
  <joint name="motor_joint" type="revolute">
    <parent link="base"/><child link="motor_rotor"/>
    <origin xyz="-0.08 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1e6" upper="1e6" effort="10" velocity="350"/>
  </joint>
  <joint name="encoder_joint" type="fixed">
    <parent link="motor_rotor"/><child link="encoder_rotor"/>
    <origin xyz="-0.05 0 0" rpy="0 0 0"/>
  </joint>
  <!-- Screw axis: the screw frame's origin is the thrust bearing (x = 0). -->
  <joint name="screw_joint" type="revolute">
    <parent link="base"/><child link="screw"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1e6" upper="1e6" effort="10" velocity="350"/>
  </joint>
  <!-- Table guide: travel 50-350 mm of the nut centre (paper 000, section 4, positions 1-3). -->
  <joint name="table_joint" type="prismatic">
    <parent link="base"/><child link="table"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.05" upper="0.35" effort="2000" velocity="0.5"/>
  </joint>
  <joint name="nut_joint" type="fixed">
    <parent link="table"/><child link="nut"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- Carriages: 120 mm apart along x, rails at y = +-90 mm, 20 mm above the screw axis (assumed). -->
  <joint name="carriage_1_joint" type="fixed">
    <parent link="table"/><child link="carriage_1"/><origin xyz="0.06 0.09 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="carriage_2_joint" type="fixed">
    <parent link="table"/><child link="carriage_2"/><origin xyz="-0.06 0.09 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="carriage_3_joint" type="fixed">
    <parent link="table"/><child link="carriage_3"/><origin xyz="0.06 -0.09 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="carriage_4_joint" type="fixed">
    <parent link="table"/><child link="carriage_4"/><origin xyz="-0.06 -0.09 0.02" rpy="0 0 0"/>
  </joint>

  <!--
    feeddrive extension. Units are in the attribute names (_m, _deg, _n_per_m, ...).
    Damping is not in Table 1. Assumed: each element's viscous damping c = k * tau with
    tau = 2e-5 s (damping ratio about 2 % at 300 Hz), and Rayleigh beta = 1e-6 s for the steel
    of the screw. Change them to fit a measurement (feeddrive diagnose does that).
  -->
  <feed_drive version="1" base_link="base">
    <!-- length_m: between the bearings; assumed 0.6 m to fit the 50-350 mm travel with the
         nut's 30 mm ball span and the bearing blocks. nominal_diameter_m: [T1 "diameter 20 mm"].
         lead_m: [T1 "pitch 20 mm"], and tan(17.7 deg) * 2 pi * 10 mm = 20.1 mm agrees.
         root_diameter_m: not in Table 1; 17.5 mm assumed (catalogue root diameter of 20 mm
         screws); it sets the section stiffness, the nominal diameter sets its mass.
         Material: steel, assumed. elements / modes: mesh density and retained fixed-interface
         modes of the reduced screw (see README, "Reduction"). -->
    <screw link="screw" joint="screw_joint" length_m="0.6" nominal_diameter_m="0.020"
           root_diameter_m="0.0175" lead_m="0.020" young_modulus_pa="2.1e11"
           poisson_ratio="0.3" density_kg_per_m3="7850" elements="40" modes="16"
           structural_damping_s="1e-6"/>
    <!-- motor: inertia = rotor 9.65e-5 + encoder 8.5e-5 [T1], read from the URDF inertials
         of the motor link and the links fixed to it. -->
    <motor link="motor_rotor" joint="motor_joint" damping_nms_per_rad="0.0"/>
    <!-- table: mass and inertia from the URDF (table + nut + carriages); travel from the limits
         of table_joint. -->
    <table link="table" joint="table_joint"/>
    <!-- [T1] axial 1.13e8 N/m, radial 1.0e8 N/m, tilting 6000 N m/rad. -->
    <thrust_bearing position_m="0.0" axial_n_per_m="1.13e8" radial_n_per_m="1.0e8"
                    tilting_nm_per_rad="6000" axial_damping_ns_per_m="2260"
                    radial_damping_ns_per_m="2000" tilting_damping_nms_per_rad="0.12"/>
    <!-- [T1] radial ball bearing 5.0e7 N/m; at the far end of the screw. -->
    <radial_bearing position_m="0.6" radial_n_per_m="5.0e7" radial_damping_ns_per_m="1000"/>
    <!-- [T1] 6500 N m/rad. -->
    <coupling torsional_nm_per_rad="6500" damping_nms_per_rad="0.13"/>
    <!-- [T1] k = 1.37e8 N/m per contact point, N = 7 points from phi = -270 to +270 deg
         (1.5 turns, 90 deg apart: representative points, not the real ball count),
         R = 10 mm ball circle, ball radius 3.969 mm (a 5/16 inch ball), helix angle 17.7 deg.
         contact_angle_deg = 75 [T1 "beta"]: read here as the angle between the contact normal
         and the radial direction, so the normal is mostly axial (axial nut stiffness
         7 * 1.37e8 * sin^2(75) * cos^2(17.7) = 8.1e8 N/m). The other reading (75 deg from the
         axis) would give 5.8e7 N/m, far below the axial stiffness of any preloaded nut of this
         size. Nut length 60 mm assumed (two nut halves and a flange). One ball set on one flank,
         as Table 1 lists it. -->
    <nut link="nut" ball_stiffness_n_per_m="1.37e8" ball_damping_ns_per_m="2740"
         contact_angle_deg="75" helix_angle_deg="17.7" ball_circle_radius_m="0.010"
         ball_radius_m="0.003969" length_m="0.06" lateral_strength="1">
      <ball_set count="7" phi_start_deg="-270" phi_end_deg="270" flank="1" axial_offset_m="0"/>
    </nut>
    <!-- [T1] lateral 1.86e8 N/m and vertical 1.37e8 N/m for the guideway joints, read as the
         table's total (shared equally by the four carriages, paper 000 Eq. 1: k_x = 8k). -->
    <guideway lateral_n_per_m="1.86e8" vertical_n_per_m="1.37e8"
              lateral_damping_ns_per_m="3720" vertical_damping_ns_per_m="2740"
              axial_damping_ns_per_m="50">
      <carriage link="carriage_1"/>
      <carriage link="carriage_2"/>
      <carriage link="carriage_3"/>
      <carriage link="carriage_4"/>
    </guideway>
    <!-- Servo (not in Table 1; all values assumed for a drive of this size and stated with
         their tuning rule). Only the time-domain path uses it (examples/feed_move.rs); the
         linear analysis (modes, FRFs) stays the open-loop mechanics.
         Reflected inertia at the motor: J = J_motor + J_screw + m p^2 = 1.815e-4 + 7.4e-5 +
         20 kg * (0.02 m / 2 pi)^2 = 4.58e-4 kg m^2.
         velocity_gain_nms_per_rad = 0.17: velocity-loop crossover K_p / J = 371 rad/s = 59 Hz,
           well below the first axial-torsional mode (271-308 Hz over the travel) and the
           torsional mode (about 1 kHz), a common rule being at most 1/4 to 1/3 of it.
         velocity_integral_time_s = 0.01: PI corner 1/T_n = 100 rad/s, about 1/4 of the
           crossover (symmetric-optimum rule T_n = 4/omega_c), 15 deg of phase lag there.
         position_gain_per_s = 50: Kv = 50 1/s (3 (m/min)/mm), inside the usual 30-60 1/s and
           below 1/4 of the velocity crossover, so the position loop is not oscillatory.
         current_bandwidth_hz = 1000: typical of a current loop at a 16 kHz PWM.
         torque_limit_nm = 7: peak torque of a servo motor with this rotor inertia (about
           1 kW class, rated 2.4 N m); 7 / 4.58e-4 * p = 49 m/s^2 of table acceleration.
         sample_time_s = 125e-6: an 8 kHz speed/position loop.
         velocity_feedforward = 0: off (set 1 to remove the following error v/Kv).
         position_feedback = motor-encoder: semi-closed loop, the usual ball-screw set-up. -->
    <servo position_gain_per_s="50" velocity_gain_nms_per_rad="0.17"
           velocity_integral_time_s="0.01" current_bandwidth_hz="1000" torque_limit_nm="7"
           sample_time_s="125e-6" velocity_feedforward="0" position_feedback="motor-encoder"/>
    <!-- Elements for effects that are off in this file (values used when switched on). -->
    <thrust_torque coefficient_m="0.0"/>
    <!-- A workpiece for `payload-mass` (assumed): a 10 kg block 300 x 200 x 50 mm resting on
         the table top (z = 75 mm above the screw axis), its centre 25 mm above the top; the
         inertia is the block's about its centre. diagnose fits its mass with this shape. -->
    <payload mass_kg="10" com_x_m="0" com_y_m="0" com_z_m="0.1"
             ixx_kgm2="0.0354" iyy_kgm2="0.0771" izz_kgm2="0.1083"/>
    <!-- [Y] payload-mass on: the workpiece block rests on this table. -->
    <effects enabled="screw-flexibility nut-lateral-stiffness bearing-compliance coupling-compliance guideway-compliance payload-mass"/>
  </feed_drive>
</robot>
