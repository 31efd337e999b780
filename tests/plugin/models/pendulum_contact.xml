<!-- Test scene: a body on a hinge joint (not a free body) whose spherical tip rests on a free
     block through a biomorph contact, and a free ball on the floor. The plugin applies the
     hinge body's wrench through mj_applyFT and the free bodies' wrenches directly.
     Units: m, kg, s, N. -->
<mujoco model="pendulum_contact">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01" contype="0" conaffinity="0"/>
    <body name="arm" pos="0 0 0.1">
      <joint name="pivot" type="hinge" axis="0 1 0" damping="0"/>
      <geom name="arm" type="capsule" fromto="0 0 0 0.05 0 -0.05" size="0.004" contype="0" conaffinity="0"/>
      <geom name="tip" type="sphere" pos="0.05 0 -0.05" size="0.01" contype="0" conaffinity="0"/>
    </body>
    <body name="block" pos="0.05 0 0.02">
      <freejoint/>
      <geom name="block_top" type="sphere" size="0.02" mass="0.05" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="tip_block">
        <config key="geom1" value="tip"/>
        <config key="geom2" value="block_top"/>
        <config key="stiffness" value="5e3,0.05"/>
        <config key="damping" value="1,1e-4"/>
      </instance>
      <instance name="block_floor">
        <config key="geom1" value="floor"/>
        <config key="geom2" value="block_top"/>
        <config key="stiffness" value="1e4,0.1"/>
        <config key="damping" value="2,2e-4"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
