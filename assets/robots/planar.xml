<!-- planar: a fast stand-in for the Go2 on small machines. A rigid body with the
     Go2 hull (0.58 x 0.386 m footprint centred 0.05 m ahead of the base), moving
     in the plane (x, y, yaw) under a velocity command tracked with acceleration
     limits (backend/sim/robots/planar). {P} is replaced by the player prefix. -->
<mujoco>
  <worldbody>
    <body name="{P}trunk" pos="0 0 0.30">
      <joint name="{P}x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="{P}y" type="slide" axis="0 1 0" damping="0"/>
      <joint name="{P}yaw" type="hinge" axis="0 0 1" damping="0"/>
      <inertial pos="0 0 0" mass="15.2" diaginertia="0.25 0.5 0.6"/>
      <geom name="{P}hull" type="box" pos="0.05 0 0" size="0.29 0.193 0.09" rgba="{RGBA}"
            contype="{CT}" conaffinity="{CA}"
            friction="0.5 0.005 0.0001"/>
      <geom name="{P}head" type="box" pos="0.32 0 0.05" size="0.03 0.08 0.04" rgba="0.1 0.1 0.1 1"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="{P}fx" joint="{P}x" ctrllimited="false"/>
    <motor name="{P}fy" joint="{P}y" ctrllimited="false"/>
    <motor name="{P}tz" joint="{P}yaw" ctrllimited="false"/>
  </actuator>
</mujoco>
