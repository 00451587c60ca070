<!-- go2: a Go2-class quadruped from primitive geometry (ALGORITHMS.md section 2:
     mujoco_menagerie unitree_go2 / unitree_ros dimensions). Trunk 6.921 kg, legs
     hip 0.678 + thigh 1.152 + calf 0.241 kg each (15.2 kg in all); thigh and calf
     0.213 m; joint ranges and torque limits of the menagerie model (knee
     45.4 N m). Bodies are ordered FL, FR, RL, RR; joints are always mapped by
     name. The 12 motors take torques computed by the PD loop in
     backend/sim/robots/go2. {P}: player prefix; {CT}/{CA}: collision bits so
     a robot collides with the floor and the other robot but not with itself. -->
<mujoco>
  <default>
    <default class="{P}go2">
      <joint damping="2" armature="0.01" frictionloss="0.2"/>
      <default class="{P}abduction">
        <joint axis="1 0 0" range="-1.047 1.047"/>
      </default>
      <default class="{P}front_thigh">
        <joint axis="0 1 0" range="-1.571 3.491"/>
      </default>
      <default class="{P}rear_thigh">
        <joint axis="0 1 0" range="-0.524 4.538"/>
      </default>
      <default class="{P}knee">
        <joint axis="0 1 0" range="-2.723 -0.838"/>
        <motor ctrlrange="-45.4 45.4"/>
      </default>
      <default class="{P}hipthigh">
        <motor ctrlrange="-23.7 23.7"/>
      </default>
      <default class="{P}body">
        <geom contype="{CT}" conaffinity="{CA}" rgba="{RGBA}" friction="0.6 0.005 0.0001"/>
      </default>
      <default class="{P}foot">
        <geom type="sphere" size="0.022" contype="{CT}" conaffinity="{CA}" friction="0.8 0.02 0.01"
              rgba="0.1 0.1 0.1 1" condim="3"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="{P}trunk" pos="0 0 0.40" childclass="{P}go2">
      <freejoint name="{P}root"/>
      <inertial pos="0.021 0 -0.005" mass="6.921" diaginertia="0.1070 0.0981 0.0245"/>
      <geom name="{P}trunk" class="{P}body" type="box" size="0.1881 0.04675 0.057"/>
      <geom name="{P}head" class="{P}body" type="box" pos="0.225 0 0.02" size="0.04 0.045 0.04"
            rgba="0.15 0.15 0.15 1"/>
      <site name="{P}imu" pos="0 0 0"/>
      <body name="{P}FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="0 0.005 0" mass="0.678" diaginertia="0.000717 0.000449 0.000449"/>
        <joint name="{P}FL_hip_joint" class="{P}abduction"/>
        <geom class="{P}body" type="cylinder" size="0.046 0.02" pos="0 0.030 0" zaxis="0 1 0"/>
        <body name="{P}FL_thigh" pos="0 0.0955 0">
          <inertial pos="0 0 -0.04" mass="1.152" diaginertia="0.0058 0.0058 0.0008"/>
          <joint name="{P}FL_thigh_joint" class="{P}front_thigh"/>
          <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.024"/>
          <body name="{P}FL_calf" pos="0 0 -0.213">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0014 0.0014 0.00003"/>
            <joint name="{P}FL_calf_joint" class="{P}knee"/>
            <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.012"/>
            <geom name="{P}FL_foot" class="{P}foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="{P}FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="0 -0.005 0" mass="0.678" diaginertia="0.000717 0.000449 0.000449"/>
        <joint name="{P}FR_hip_joint" class="{P}abduction"/>
        <geom class="{P}body" type="cylinder" size="0.046 0.02" pos="0 -0.030 0" zaxis="0 1 0"/>
        <body name="{P}FR_thigh" pos="0 -0.0955 0">
          <inertial pos="0 0 -0.04" mass="1.152" diaginertia="0.0058 0.0058 0.0008"/>
          <joint name="{P}FR_thigh_joint" class="{P}front_thigh"/>
          <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.024"/>
          <body name="{P}FR_calf" pos="0 0 -0.213">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0014 0.0014 0.00003"/>
            <joint name="{P}FR_calf_joint" class="{P}knee"/>
            <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.012"/>
            <geom name="{P}FR_foot" class="{P}foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="{P}RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0 0.005 0" mass="0.678" diaginertia="0.000717 0.000449 0.000449"/>
        <joint name="{P}RL_hip_joint" class="{P}abduction"/>
        <geom class="{P}body" type="cylinder" size="0.046 0.02" pos="0 0.030 0" zaxis="0 1 0"/>
        <body name="{P}RL_thigh" pos="0 0.0955 0">
          <inertial pos="0 0 -0.04" mass="1.152" diaginertia="0.0058 0.0058 0.0008"/>
          <joint name="{P}RL_thigh_joint" class="{P}rear_thigh"/>
          <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.024"/>
          <body name="{P}RL_calf" pos="0 0 -0.213">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0014 0.0014 0.00003"/>
            <joint name="{P}RL_calf_joint" class="{P}knee"/>
            <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.012"/>
            <geom name="{P}RL_foot" class="{P}foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
      <body name="{P}RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0 -0.005 0" mass="0.678" diaginertia="0.000717 0.000449 0.000449"/>
        <joint name="{P}RR_hip_joint" class="{P}abduction"/>
        <geom class="{P}body" type="cylinder" size="0.046 0.02" pos="0 -0.030 0" zaxis="0 1 0"/>
        <body name="{P}RR_thigh" pos="0 -0.0955 0">
          <inertial pos="0 0 -0.04" mass="1.152" diaginertia="0.0058 0.0058 0.0008"/>
          <joint name="{P}RR_thigh_joint" class="{P}rear_thigh"/>
          <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.024"/>
          <body name="{P}RR_calf" pos="0 0 -0.213">
            <inertial pos="0 0 -0.1" mass="0.241" diaginertia="0.0014 0.0014 0.00003"/>
            <joint name="{P}RR_calf_joint" class="{P}knee"/>
            <geom class="{P}body" type="capsule" fromto="0 0 0 0 0 -0.19" size="0.012"/>
            <geom name="{P}RR_foot" class="{P}foot" pos="0 0 -0.213"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="{P}FL_hip" joint="{P}FL_hip_joint" class="{P}hipthigh"/>
    <motor name="{P}FL_thigh" joint="{P}FL_thigh_joint" class="{P}hipthigh"/>
    <motor name="{P}FL_calf" joint="{P}FL_calf_joint" class="{P}knee"/>
    <motor name="{P}FR_hip" joint="{P}FR_hip_joint" class="{P}hipthigh"/>
    <motor name="{P}FR_thigh" joint="{P}FR_thigh_joint" class="{P}hipthigh"/>
    <motor name="{P}FR_calf" joint="{P}FR_calf_joint" class="{P}knee"/>
    <motor name="{P}RL_hip" joint="{P}RL_hip_joint" class="{P}hipthigh"/>
    <motor name="{P}RL_thigh" joint="{P}RL_thigh_joint" class="{P}hipthigh"/>
    <motor name="{P}RL_calf" joint="{P}RL_calf_joint" class="{P}knee"/>
    <motor name="{P}RR_hip" joint="{P}RR_hip_joint" class="{P}hipthigh"/>
    <motor name="{P}RR_thigh" joint="{P}RR_thigh_joint" class="{P}hipthigh"/>
    <motor name="{P}RR_calf" joint="{P}RR_calf_joint" class="{P}knee"/>
  </actuator>
</mujoco>
