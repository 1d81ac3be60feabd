<!-- A test model for drake-cable: an MJCF chain (hinge, hinge, slide) in a rotated body frame. -->
<mujoco model="mj_arm">
  <worldbody>
    <body name="upper" pos="0 0 1" euler="0 0 30">
      <joint name="shoulder" type="hinge" axis="0 1 0" range="-1 1" limited="true"/>
      <inertial pos="0 0 -0.25" mass="1.0" diaginertia="0.02 0.02 0.001"/>
      <body name="lower" pos="0 0 -0.5">
        <joint name="elbow" type="hinge" axis="1 0 0"/>
        <inertial pos="0 0 -0.2" mass="0.5" diaginertia="0.008 0.008 0.0005"/>
        <body name="slider" pos="0 0 -0.4">
          <joint name="extend" type="slide" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
