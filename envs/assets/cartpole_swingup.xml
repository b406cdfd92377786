<!-- Cart-pole for the swing-up task of PETS (Chua et al. 2018): pole 0.6 m, timestep 0.02 s with RK4,
     joint damping 1, cart on a +-2.5 m rail, motor gear 100 with control in [-3, 3].
     Written for regmpc; hinge angle 0 is the pole hanging down. -->
<mujoco model="cartpole_swingup">
  <compiler inertiafromgeom="true"/>
  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.02"/>
  <default>
    <joint armature="0" damping="1" limited="true"/>
    <geom contype="0" conaffinity="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
    <motor ctrllimited="true" ctrlrange="-3 3"/>
  </default>
  <worldbody>
    <light pos="0 -2 3" dir="0 1 -1"/>
    <geom name="rail" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.02 3" rgba="0.3 0.3 0.7 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="slider" type="slide" axis="1 0 0" pos="0 0 0" range="-2.5 2.5"/>
      <geom name="cart" type="capsule" pos="0 0 0" quat="0.707 0 0.707 0" size="0.1 0.1"/>
      <body name="pole" pos="0 0 0">
        <joint name="hinge" type="hinge" axis="0 1 0" pos="0 0 0" limited="false"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0.001 0 -0.6" size="0.049 0.3" rgba="0 0.7 0.7 1"/>
        <site name="tip" pos="0 0 -0.6" size="0.01"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="slide" joint="slider" gear="100"/>
  </actuator>
</mujoco>
