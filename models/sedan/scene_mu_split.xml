<mujoco model="sedan mu-split wide">
  <include file="sedan.xml"/>

  <statistic center="0 0 0.5" extent="5"/>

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
    <light pos="0 0 10" dir="0 0 -1" directional="true"/>
    <!-- mu-split: the road's left half (y > 0) is the tire's own surface, the right half (y < 0) -->
    <!-- is given a lower friction by name ("split_right"); both tops at z = 0. -->
    <geom name="split_left" type="box" size="80 15 0.1" pos="60 15 -0.1" material="groundplane"/>
    <geom name="split_right" type="box" size="80 15 0.1" pos="60 -15 -0.1" rgba="0.3 0.4 0.6 1"/>
  </worldbody>
</mujoco>
