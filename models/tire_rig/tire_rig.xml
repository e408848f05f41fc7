<mujoco model="tire_rig">
  <!-- A tire test rig: a wheel on a carriage with prescribed speed, spin and slip angle.  See README.md. -->
  <compiler angle="radian" autolimits="true"/>

  <!-- implicitfast: the stiff velocity servos are integrated implicitly. -->
  <option timestep="0.001" integrator="implicitfast"/>

  <default>
    <default class="tire_rig">
      <joint damping="0" armature="0" frictionloss="0"/>
      <geom contype="0" conaffinity="0"/>
      <default class="visual">
        <geom group="2" density="0"/>
      </default>
      <default class="tire">
        <geom type="cylinder" size="0.316 0.1025" euler="1.5707963 0 0" group="2" density="0" rgba="0.1 0.1 0.1 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="carriage" pos="0 0 0.316" childclass="tire_rig">
      <joint name="rig_x" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0.5" mass="100" diaginertia="10 10 10"/>
      <geom class="visual" type="box" size="0.4 0.3 0.03" pos="0 0 0.6" rgba="0.5 0.5 0.6 1"/>
      <!-- Load: 349 kg on the vertical slide + 1 kg fork + 10 kg rim = 360 kg, F_N = 3.53 kN at rest. -->
      <body name="strut">
        <joint name="rig_z" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 0.4" mass="349" diaginertia="10 10 10"/>
        <geom class="visual" type="capsule" fromto="0 0 0.6 0 0 0.4" size="0.03" rgba="0.4 0.4 0.4 1"/>
        <body name="fork">
          <joint name="steer" type="hinge" axis="0 0 1"/>
          <inertial pos="0 0 0.2" mass="1" diaginertia="0.5 0.5 0.5"/>
          <geom class="visual" type="capsule" fromto="0 0.15 0.4 0 0.15 0" size="0.015" rgba="0.4 0.4 0.4 1"/>
          <body name="wheel">
            <joint name="wheel_spin" type="hinge" axis="0 1 0"/>
            <inertial pos="0 0 0" mass="10" diaginertia="0.25 0.4 0.25"/>
            <geom name="tire" class="tire"/>
            <geom name="spoke" class="visual" type="box" size="0.25 0.11 0.02" rgba="0.8 0.8 0.8 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- ctrl = carriage speed (m/s), wheel spin (rad/s) and slip angle (rad). -->
    <velocity name="speed" joint="rig_x" kv="1e6"/>
    <velocity name="spin" joint="wheel_spin" kv="1e5"/>
    <position name="slip_angle" joint="steer" kp="1e6" kv="1e4"/>
  </actuator>
</mujoco>
