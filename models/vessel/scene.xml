<mujoco model="vessel scene">
  <include file="vessel.xml"/>

  <statistic center="0 0 0" extent="3"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-35"/>
  </visual>

  <asset>
    <texture name="water" type="2d" builtin="checker" rgb1="0.05 0.25 0.45" rgb2="0.06 0.28 0.5"
             width="512" height="512"/>
    <material name="water" texture="water" texrepeat="2 2" texuniform="true" reflectance="0.3"
              rgba="1 1 1 0.85"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <!-- visual only -->
    <geom name="water" type="plane" size="0 0 0.05" material="water" contype="0" conaffinity="0"
          group="2"/>
  </worldbody>
</mujoco>
