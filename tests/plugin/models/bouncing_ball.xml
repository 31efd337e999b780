<!-- Test scene for the contact options: a 30 g ball (R = 20 mm) on the floor through a
     unilateral contact; tests toss it up (it separates and lands again) or push it sideways
     (with slip=true it slides). Units: m, kg, s, N. -->
<mujoco model="bouncing_ball">
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01" contype="0" conaffinity="0"/>
    <body name="ball" pos="0 0 0.02">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="ball_floor">
        <config key="geom1" value="floor"/>
        <config key="geom2" value="ball"/>
        <config key="quat2" value="0.5,-0.5,-0.5,-0.5"/>
        <config key="stiffness" value="1e4,0.1"/>
        <config key="damping" value="2,2e-4"/>
        <config key="unilateral" value="true"/>
        @SLIP@
      </instance>
    </plugin>
  </extension>
</mujoco>
