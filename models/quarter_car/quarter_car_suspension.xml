<mujoco model="quarter_car_suspension">
  <!-- Quarter car with a spring-damper suspension between body and wheel.  See README.md. -->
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
        <geom type="cylinder" size="0.316 0.1025" euler="1.5707963 0 0" group="2" density="0" rgba="0.1 0.1 0.1 1"/>
      </default>
      <default class="brake">
        <general gainprm="0" biastype="user" ctrllimited="true" ctrlrange="0 20000"/>
      </default>
      <default class="suspension">
        <!-- 30 kN/m, 1.8 kN s/m: body mode near 1.5 Hz, damping ratio about 0.3. -->
        <joint type="slide" axis="0 0 1" stiffness="30000" damping="1800" springref="0"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="car" pos="0 0 0.316" childclass="quarter_car">
      <joint name="car_x" type="slide" axis="1 0 0"/>
      <joint name="car_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0.3" mass="320" diaginertia="20 20 20"/>
      <geom class="visual" type="box" size="0.3 0.2 0.05" pos="0 0 0.45" rgba="0.6 0.6 0.7 1"/>
      <body name="hub">
        <joint name="suspension" class="suspension"/>
        <inertial pos="0 0 0" mass="30" diaginertia="0.5 0.5 0.5"/>
        <geom class="visual" type="capsule" fromto="0 0 0.4 0 0.2 0" size="0.02" rgba="0.4 0.4 0.4 1"/>
        <body name="wheel">
          <joint name="wheel_spin" type="hinge" axis="0 1 0" solreffriction="0.002 1"/>
          <inertial pos="0 0 0" mass="10" diaginertia="0.25 0.4 0.25"/>
          <geom name="tire" class="tire"/>
          <geom name="spoke" class="visual" type="box" size="0.25 0.11 0.02" rgba="0.8 0.8 0.8 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="wheel_torque" joint="wheel_spin" gear="1"/>
    <general name="wheel_brake" class="brake" joint="wheel_spin"/>
  </actuator>
</mujoco>
