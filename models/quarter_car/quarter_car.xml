<mujoco model="quarter_car">
  <!-- Quarter car with a rigid suspension (MODEL.md section 8).  See README.md. -->
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <default>
    <default class="quarter_car">
      <joint damping="0" armature="0" frictionloss="0"/>
      <geom contype="0" conaffinity="0"/>
      <default class="visual">
        <geom group="2" density="0"/>
      </default>
      <default class="tire">
        <!-- The tire force comes from mjtire; native contact must stay off. -->
        <geom type="cylinder" size="0.316 0.1025" euler="1.5707963 0 0" group="2" density="0" rgba="0.1 0.1 0.1 1"/>
      </default>
      <default class="brake">
        <!-- An mjtire brake: ctrl = brake torque command (N m); mjtire supplies the force (user bias). -->
        <general gainprm="0" biastype="user" ctrllimited="true" ctrlrange="0 20000"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Wheel centre at the car's origin; car_z = 0 puts it at the tire's unloaded radius. -->
    <body name="car" pos="0 0 0.316" childclass="quarter_car">
      <joint name="car_x" type="slide" axis="1 0 0"/>
      <joint name="car_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0.3" mass="350" diaginertia="20 20 20"/>
      <geom class="visual" type="box" size="0.3 0.2 0.05" pos="0 0 0.45" rgba="0.6 0.6 0.7 1"/>
      <geom class="visual" type="capsule" fromto="0 0 0.4 0 0.2 0" size="0.02" rgba="0.4 0.4 0.4 1"/>
      <body name="wheel">
        <joint name="wheel_spin" type="hinge" axis="0 1 0" solreffriction="0.002 1"/>
        <!-- Rim: 10 kg, I = 0.4 kg m^2 about the spin axis (the tire's own mass is in the lattice). -->
        <inertial pos="0 0 0" mass="10" diaginertia="0.25 0.4 0.25"/>
        <geom name="tire" class="tire"/>
        <geom name="spoke" class="visual" type="box" size="0.25 0.11 0.02" rgba="0.8 0.8 0.8 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- Drive torque on the spin hinge, N m (a motor: negative values would spin a held wheel backwards). -->
    <motor name="wheel_torque" joint="wheel_spin" gear="1"/>
    <!-- Brake: ctrl = brake torque command T >= 0 (N m).  It opposes the spin with up to T and holds the -->
    <!-- wheel at rest, never driving it (mjtire.brakes; needs mjtire installed, else it exerts nothing). -->
    <general name="wheel_brake" class="brake" joint="wheel_spin"/>
  </actuator>
</mujoco>
