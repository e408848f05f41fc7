<mujoco model="sedan">
  <!-- A passenger car on four mjtire tires: chassis on a free joint, each wheel on a suspension -->
  <!-- slide, the front wheels on steer hinges, every wheel on a spin hinge with a drive motor and an -->
  <!-- mjtire brake.  See README.md. -->
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <!-- 16 values per tire for mjtire's userdata copy (mjtire.car.TIRE_FIELDS). -->
  <size nuserdata="64"/>

  <default>
    <default class="sedan">
      <joint damping="0" armature="0" frictionloss="0"/>
      <geom contype="0" conaffinity="0"/>
      <default class="visual">
        <geom group="2" density="0"/>
      </default>
      <default class="tire">
        <!-- 205/55 R16: radius 0.316 m, width 0.205 m.  The tire force comes from mjtire; native contact stays off. -->
        <geom type="cylinder" size="0.316 0.1025" euler="1.5707963 0 0" group="2" density="0" rgba="0.1 0.1 0.1 1"/>
      </default>
      <default class="suspension">
        <!-- Front wheel rate 30 kN/m preloaded by the static corner load (springref: 4.0 kN), 3 kN s/m. -->
        <joint type="slide" axis="0 0 1" stiffness="30000" damping="3000" springref="-0.1335" range="-0.15 0.15"/>
        <default class="suspension_rear">
          <!-- Rear 22 kN/m preloaded by 2.86 kN, 2.2 kN s/m: ride frequencies 1.36 Hz front, 1.38 Hz rear. -->
          <joint stiffness="22000" damping="2200" springref="-0.130"/>
        </default>
      </default>
      <default class="steer">
        <joint type="hinge" axis="0 0 1" range="-0.6 0.6"/>
      </default>
      <default class="spin">
        <joint type="hinge" axis="0 1 0"/>
      </default>
    </default>
    <default class="drive">
      <motor gear="1" ctrllimited="true" ctrlrange="-3000 3000"/>
    </default>
    <default class="brake">
      <!-- An mjtire brake: ctrl = brake torque command (N m); mjtire supplies the force (mjtire.brakes). -->
      <general gainprm="0" biastype="user" ctrllimited="true" ctrlrange="0 20000"/>
    </default>
    <default class="steering">
      <!-- Through the steering ratio 15 (gear): ctrl is the steering-wheel angle (rad, +-1.4 turns); -->
      <!-- kp 20000 / 15^2 keeps 20 kN m/rad at the road wheel. -->
      <position gear="15" kp="88.9" dampratio="1" ctrllimited="true" ctrlrange="-9 9"/>
    </default>
  </default>

  <custom>
    <!-- mjtire's car runner: the share of Ackermann steering geometry (0 parallel, 1 full). -->
    <numeric name="mjtire_ackermann" data="0.5"/>
  </custom>

  <worldbody>
    <!-- Wheel centres at the chassis origin's height: z = 0.316 m puts the tires on the road unloaded. -->
    <body name="chassis" pos="0 0 0.316" childclass="sedan">
      <freejoint name="chassis"/>
      <!-- CG 0.225 m ahead of mid-wheelbase and 0.25 m above the wheel centres: 58/42 static axle loads, h = 0.55 m. -->
      <inertial pos="0.225 0 0.25" mass="1400" diaginertia="540 2100 2300"/>
      <geom name="body" class="visual" type="box" size="2.2 0.85 0.3" pos="0 0 0.5" rgba="0.6 0.6 0.7 1"/>
      <body name="front_left_wheel" pos="1.35 0.775 0">
        <joint name="front_left_suspension" class="suspension"/>
        <joint name="front_left_steer" class="steer"/>
        <joint name="front_left_spin" class="spin"/>
        <!-- Hub, rim and brake: 15 kg, 0.6 kg m^2 about the spin axis (the tire's own mass is in the lattice). -->
        <inertial pos="0 0 0" mass="15" diaginertia="0.45 0.6 0.45"/>
        <geom name="front_left_tire" class="tire"/>
        <geom class="visual" type="cylinder" size="0.2 0.105" euler="1.5707963 0 0" rgba="0.7 0.7 0.7 1"/>
      </body>
      <body name="front_right_wheel" pos="1.35 -0.775 0">
        <joint name="front_right_suspension" class="suspension"/>
        <joint name="front_right_steer" class="steer"/>
        <joint name="front_right_spin" class="spin"/>
        <!-- Hub, rim and brake: 15 kg, 0.6 kg m^2 about the spin axis (the tire's own mass is in the lattice). -->
        <inertial pos="0 0 0" mass="15" diaginertia="0.45 0.6 0.45"/>
        <geom name="front_right_tire" class="tire"/>
        <geom class="visual" type="cylinder" size="0.2 0.105" euler="1.5707963 0 0" rgba="0.7 0.7 0.7 1"/>
      </body>
      <body name="rear_left_wheel" pos="-1.35 0.775 0">
        <joint name="rear_left_suspension" class="suspension_rear"/>
        <joint name="rear_left_spin" class="spin"/>
        <!-- Hub, rim and brake: 15 kg, 0.6 kg m^2 about the spin axis (the tire's own mass is in the lattice). -->
        <inertial pos="0 0 0" mass="15" diaginertia="0.45 0.6 0.45"/>
        <geom name="rear_left_tire" class="tire"/>
        <geom class="visual" type="cylinder" size="0.2 0.105" euler="1.5707963 0 0" rgba="0.7 0.7 0.7 1"/>
      </body>
      <body name="rear_right_wheel" pos="-1.35 -0.775 0">
        <joint name="rear_right_suspension" class="suspension_rear"/>
        <joint name="rear_right_spin" class="spin"/>
        <!-- Hub, rim and brake: 15 kg, 0.6 kg m^2 about the spin axis (the tire's own mass is in the lattice). -->
        <inertial pos="0 0 0" mass="15" diaginertia="0.45 0.6 0.45"/>
        <geom name="rear_right_tire" class="tire"/>
        <geom class="visual" type="cylinder" size="0.2 0.105" euler="1.5707963 0 0" rgba="0.7 0.7 0.7 1"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- Anti-roll bars: a spring on the left-right difference of the suspension travel (bar rate at the -->
    <!-- wheel, N/m): 36 kN m/rad front, 12 kN m/rad rear, on top of the springs' 36 and 26 kN m/rad. -->
    <fixed name="front_anti_roll" stiffness="15000">
      <joint joint="front_left_suspension" coef="1"/>
      <joint joint="front_right_suspension" coef="-1"/>
    </fixed>
    <fixed name="rear_anti_roll" stiffness="5000">
      <joint joint="rear_left_suspension" coef="1"/>
      <joint joint="rear_right_suspension" coef="-1"/>
    </fixed>
  </tendon>

  <actuator>
    <!-- Drive torque on each spin hinge (N m); brake torque command (N m, >= 0); steering-wheel angle (rad) through the steering ratio. -->
    <motor name="front_left_drive" class="drive" joint="front_left_spin"/>
    <motor name="front_right_drive" class="drive" joint="front_right_spin"/>
    <motor name="rear_left_drive" class="drive" joint="rear_left_spin"/>
    <motor name="rear_right_drive" class="drive" joint="rear_right_spin"/>
    <general name="front_left_brake" class="brake" joint="front_left_spin"/>
    <general name="front_right_brake" class="brake" joint="front_right_spin"/>
    <general name="rear_left_brake" class="brake" joint="rear_left_spin"/>
    <general name="rear_right_brake" class="brake" joint="rear_right_spin"/>
    <position name="front_left_steering" class="steering" joint="front_left_steer"/>
    <position name="front_right_steering" class="steering" joint="front_right_steer"/>
  </actuator>

  <keyframe>
    <!-- At rest on level ground on the default tires, brakes on (settled for 4 s with mjtire). -->
    <key name="standing" qpos="0 0 0.299688 1 0 0.000969 0 0.0000496 0 0 0.0000496 0 0 0.0000244 0 0.0000244 0"/>
  </keyframe>

  <sensor>
    <!-- mjtire fills these with each tire's TIRE_FIELDS (mjtire.car). -->
    <user name="front_left_tire" objtype="body" objname="front_left_wheel" dim="16" needstage="vel" datatype="real"/>
    <user name="front_right_tire" objtype="body" objname="front_right_wheel" dim="16" needstage="vel" datatype="real"/>
    <user name="rear_left_tire" objtype="body" objname="rear_left_wheel" dim="16" needstage="vel" datatype="real"/>
    <user name="rear_right_tire" objtype="body" objname="rear_right_wheel" dim="16" needstage="vel" datatype="real"/>
  </sensor>
</mujoco>
