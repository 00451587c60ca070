<!-- The touchdown field: floor, lights and looks. The boundary and the lines are
     added by backend/sim/world.cpp from the game rules (they are config keys);
     each player's robot is merged in from assets/robots/NAME.xml. -->
<mujoco model="touchdown">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" cone="elliptic" impratio="100"/>
  <!-- Small per-game memory: training runs thousands of games at once. A go2
       pair uses about 5000 stack words, 10 contacts and 54 constraint rows
       (measured over random play); these limits have 3 to 6 times that. Small
       textures too: randomized games each hold a copy of the model. -->
  <size nconmax="40" njmax="150" nstack="30000"/>
  <visual>
    <global offwidth="1920" offheight="1080"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.6 0.6 0.6" specular="0.1 0.1 0.1"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.8" rgb2="0.15 0.18 0.25"
             width="32" height="32"/>
    <texture name="turf" type="2d" builtin="checker" rgb1="0.20 0.42 0.22" rgb2="0.22 0.46 0.24"
             width="64" height="64"/>
    <material name="turf" texture="turf" texrepeat="8 8" reflectance="0.05"/>
    <material name="line" rgba="0.95 0.95 0.95 1"/>
    <material name="boundary" rgba="0.95 0.85 0.2 1"/>
    <material name="goal0" rgba="0.25 0.45 0.95 1"/>
    <material name="goal1" rgba="0.95 0.3 0.25 1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 6" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"
           castshadow="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="turf" friction="1 0.005 0.0001"
          condim="3"/>
  </worldbody>
</mujoco>
