<!-- human: the human opponent of hardware trials, a planar body (x, y; heading
     follows the motion) with human speed and acceleration limits, driven by an
     external velocity command (keyboard, gamepad, scripts, or a replayed track). -->
<mujoco>
  <worldbody>
    <body name="{P}trunk" pos="0 0 0.90">
      <joint name="{P}x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="{P}y" type="slide" axis="0 1 0" damping="0"/>
      <joint name="{P}yaw" type="hinge" axis="0 0 1" damping="0"/>
      <inertial pos="0 0 0" mass="70" diaginertia="8 8 1.5"/>
      <geom name="{P}hull" type="capsule" fromto="0 0 -0.6 0 0 0.55" size="{R}" rgba="{RGBA}"
            contype="{CT}" conaffinity="{CA}"
            friction="0.5 0.005 0.0001"/>
      <geom name="{P}head" type="sphere" pos="0 0 0.8" size="0.11" rgba="0.9 0.75 0.6 1"
            contype="0" conaffinity="0"/>
      <geom name="{P}nose" type="box" pos="0.12 0 0.8" size="0.03 0.03 0.02" rgba="0.2 0.2 0.2 1"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="{P}fx" joint="{P}x" ctrllimited="false"/>
    <motor name="{P}fy" joint="{P}y" ctrllimited="false"/>
    <motor name="{P}tz" joint="{P}yaw" ctrllimited="false"/>
  </actuator>
</mujoco>
