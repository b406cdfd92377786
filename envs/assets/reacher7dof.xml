<!-- 7-DoF PR2-style arm for the 3-D reaching task of PETS (Chua et al. 2018), written for regmpc from
     that task's kinematics and dynamics: no gravity, timestep 0.01 s with RK4, shoulder pan at
     (0, -0.188, 0), upper arm 0.4 m, forearm 0.321 m, end effector 0.16828 m beyond the wrist along
     the gripper (site "end_effector"), torques in [-20, 20]. The goal is a free point moved by three
     slide joints (qpos[7:10] is its world position). -->
<mujoco model="reacher7dof">
  <compiler inertiafromgeom="true" angle="radian" coordinate="local"/>
  <option timestep="0.01" gravity="0 0 0" iterations="20" integrator="RK4"/>
  <default>
    <joint armature="0.04" damping="1" limited="true"/>
    <geom friction=".5 .1 .1" margin="0.002" condim="1" contype="0" conaffinity="0"/>
  </default>
  <worldbody>
    <light pos="0 0 5"/>
    <body name="shoulder_pan" pos="0 -0.188 0">
      <geom type="capsule" fromto="0 0 -0.4 0 0 0.2" size="0.1" rgba="0.6 0.6 0.6 1"/>
      <joint name="shoulder_pan" type="hinge" axis="0 0 1" range="-2.2854 1.714602" damping="10.0"/>
      <body name="shoulder_lift" pos="0.1 0 0">
        <geom type="capsule" fromto="0 -0.1 0 0 0.1 0" size="0.1"/>
        <joint name="shoulder_lift" type="hinge" axis="0 1 0" range="-0.5236 1.3963" damping="10.0"/>
        <body name="upper_arm_roll" pos="0 0 0">
          <geom type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02"/>
          <joint name="upper_arm_roll" type="hinge" axis="1 0 0" range="-3.9 0.8" damping="0.1"/>
          <body name="upper_arm" pos="0 0 0">
            <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.06"/>
            <body name="elbow_flex" pos="0.4 0 0">
              <geom type="capsule" fromto="0 -0.02 0 0 0.02 0" size="0.06"/>
              <joint name="elbow_flex" type="hinge" axis="0 1 0" range="-2.3213 0" damping="1.0"/>
              <body name="forearm_roll" pos="0 0 0">
                <geom type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02"/>
                <joint name="forearm_roll" type="hinge" axis="1 0 0" limited="false" damping="0.1"/>
                <body name="forearm" pos="0 0 0">
                  <geom type="capsule" fromto="0 0 0 0.321 0 0" size="0.05"/>
                  <body name="wrist_flex" pos="0.321 0 0">
                    <geom type="capsule" fromto="0 -0.02 0 0 0.02 0" size="0.01"/>
                    <joint name="wrist_flex" type="hinge" axis="0 1 0" range="-2.094 0" damping="0.1"/>
                    <body name="wrist_roll" pos="0 0 0">
                      <geom type="capsule" fromto="-0.02 0 0 0.02 0 0" size="0.01"/>
                      <joint name="wrist_roll" type="hinge" axis="1 0 0" limited="false" damping="0.1"/>
                      <body name="gripper_palm" pos="0 0 0">
                        <geom type="capsule" fromto="0.05 0 -0.02 0.05 0 0.02" size="0.05"/>
                        <geom type="capsule" fromto="0.07691 0.03 0 0.16828 0.03495 0" size="0.01"/>
                        <geom type="capsule" fromto="0.16828 0.03495 0 0.25965 0.03495 0" size="0.01"/>
                        <geom type="capsule" fromto="0.07691 -0.03 0 0.16828 -0.03495 0" size="0.01"/>
                        <geom type="capsule" fromto="0.16828 -0.03495 0 0.25965 -0.03495 0" size="0.01"/>
                        <site name="end_effector" pos="0.16828 0 0" size="0.01" rgba="0.2 0.9 0.2 1"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="goal" pos="0 0 0">
      <joint name="goal_x" type="slide" axis="1 0 0" armature="0" damping="0" limited="false"/>
      <joint name="goal_y" type="slide" axis="0 1 0" armature="0" damping="0" limited="false"/>
      <joint name="goal_z" type="slide" axis="0 0 1" armature="0" damping="0" limited="false"/>
      <geom name="goal" type="sphere" size=".035" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="shoulder_pan" ctrlrange="-20.0 20.0" ctrllimited="true"/>
    <motor joint="shoulder_lift" ctrlrange="-20.0 20.0" ctrllimited="true"/>
    <motor joint="upper_arm_roll" ctrlrange="-20.0 20.0" ctrllimited="true"/>
    <motor joint="elbow_flex" ctrlrange="-20.0 20.0" ctrllimited="true"/>
    <motor joint="forearm_roll" ctrlrange="-20.0 20.0" ctrllimited="true"/>
    <motor joint="wrist_flex" ctrlrange="-20.0 20.0" ctrllimited="true"/>
    <motor joint="wrist_roll" ctrlrange="-20.0 20.0" ctrllimited="true"/>
  </actuator>
</mujoco>
