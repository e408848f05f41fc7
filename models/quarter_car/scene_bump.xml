<mujoco model="quarter_car_suspension bump scene">
  <include file="quarter_car_suspension.xml"/>

  <statistic center="0 0 0.4" extent="1.5"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20"/>
  </visual>

  <asset>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"/>
    <!-- A bump 2 cm high and 0.3 m long across the road, its leading edge at x = 3 m. -->
    <geom name="bump" type="box" size="0.15 1 0.01" pos="3.15 0 0.01" rgba="0.7 0.5 0.3 1"/>
  </worldbody>
</mujoco>
