<mujoco model="quarter_car wet patch scene">
  <include file="quarter_car.xml"/>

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
    <!-- The road is two boxes, tops at z = 0: dry (x < 15 m) and a wet patch (x > 15 m); a vehicle -->
    <!-- scenario gives the patch its friction by name ([surfaces.wet_patch] friction_scale = 0.5). -->
    <geom name="dry" type="box" size="10 2 0.1" pos="5 0 -0.1" material="groundplane"/>
    <geom name="wet_patch" type="box" size="50 2 0.1" pos="65 0 -0.1" rgba="0.2 0.25 0.35 1"/>
  </worldbody>
</mujoco>
