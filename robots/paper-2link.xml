<!--
  The paper's planar two-link arm (Table 2) for MuJoCo, the same arm as paper-2link.urdf and
  the closed form `planar2`: horizontal, both hinge axes along z, gravity along -z (it does not
  act on the joints), no friction, no damping, no armature, no contacts.

  Source: "A Robust Fuzzy Tracking Control Scheme for Robotic Manipulators with Experimental
  Verification", Section 4.1 and Table 2:
    m  = 0.471, 0.096 kg;   l  = 0.154, 0.205 m;   lc = 0.154, 0.1025 m;
    I  = m l^2 / 12 = 0.00093, 0.00033 kg m^2 (about the centre of mass, normal to the plane).
  Each link is a thin rod along its x axis: Iyy = Izz = I, and Ixx = 1e-8 instead of 0 because
  MuJoCo refuses a zero principal inertia (about x it never rotates, so it changes nothing).
  Joint 1 is q1 from the base x axis, joint 2 is q2 relative to link 1.

  Actuators: one torque motor per joint (gear 1, unlimited): ctrl is the joint torque [N m].
  The geoms are for looking only (no mass, no contacts); the inertials are Table 2's.
  Integration: RK4 at 0.25 ms, the step of fuzzytrack's default scenarios (4 per 1 ms period).
-->
<mujoco model="paper-2link">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.00025" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <default>
    <joint type="hinge" axis="0 0 1" damping="0" armature="0" frictionloss="0"/>
    <geom type="capsule" size="0.008" mass="0" contype="0" conaffinity="0" rgba="0.6 0.6 0.65 1"/>
  </default>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="joint1"/>
      <inertial pos="0.154 0 0" mass="0.471" diaginertia="1e-8 0.00093 0.00093"/>
      <geom fromto="0 0 0 0.154 0 0"/>
      <body name="link2" pos="0.154 0 0">
        <joint name="joint2"/>
        <inertial pos="0.1025 0 0" mass="0.096" diaginertia="1e-8 0.00033 0.00033"/>
        <geom fromto="0 0 0 0.205 0 0"/>
        <site name="tip" pos="0.205 0 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="joint1" joint="joint1" gear="1"/>
    <motor name="joint2" joint="joint2" gear="1"/>
  </actuator>
</mujoco>
