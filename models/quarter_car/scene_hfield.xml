<mujoco model="quarter_car heightfield scene">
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
    <hfield name="road" nrow="3" ncol="3" size="50 2 0.1 0.1" elevation="1 1 1 1 1 1 1 1 1"/>
  </asset>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <!-- The road is a flat heightfield (all elevations equal: its surface is at z = 0) from x = -5 to 95 m. -->
    <geom name="road" type="hfield" hfield="road" pos="45 0 0" material="groundplane"/>
  </worldbody>
</mujoco>
