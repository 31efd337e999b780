<!-- A ball (R = 0.02 m, 30 g) on a 10 degree incline: the plane stays level and gravity is
     tilted by 10 degrees towards +x (9.81 (sin 10, 0, -cos 10) m/s^2), so the ball rolls along
     +x turning about +y, on the equator of its contact chart (quat2, as in models/sphere_plane.xml).
     One biomorph rolling contact with passive_rolling=true; mu_t = 1e4 N/m presses it by
     h = m g cos(10) / mu_t = 2.9e-5 m, and the rolling friction force (2/7) m g sin(10) shears it
     by t = 1.5e-6 m. tests/plugin/passive_rolling_creep_test.cc measures its creep (and varies
     the stiffness, the radius, the angle and the timestep by editing this text). -->
<mujoco model="sphere_incline">
  <option timestep="1e-4" integrator="Euler" gravity="1.70348 0 -9.66096"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.01"/>
    <body name="ball" pos="0 0 0.02">
      <freejoint name="ball_free"/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="world" body2="ball"/>
  </contact>
  <extension>
    <plugin plugin="biomorph.contact">
      <!-- damping d / mu = 2e-4 s >= timestep keeps explicit Euler dissipative -->
      <instance name="ball_floor">
        <config key="geom1" value="floor"/>
        <config key="geom2" value="ball"/>
        <config key="quat2" value="0.5,-0.5,-0.5,-0.5"/>
        <config key="stiffness" value="1e4,0.1"/>
        <config key="damping" value="2,2e-4"/>
        <config key="passive_rolling" value="true"/>
        <config key="tolerance" value="1e-3"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
