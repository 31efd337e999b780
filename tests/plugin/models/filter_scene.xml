<!-- Test scene for the collision check: a ball resting on the floor through a biomorph contact
     (the <exclude> keeps MuJoCo's ball-floor contact out of the plugin's way; without it the load
     fails), and a box that falls onto a table (MuJoCo's contact must stay). Units: m, kg, s, N. -->
<mujoco model="filter_scene">
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01"/>
    <geom name="table" type="box" pos="0.3 0 0.05" size="0.1 0.1 0.05"/>
    <body name="ball" pos="0 0 0.02">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03"/>
    </body>
    <body name="box" pos="0.3 0 0.13">
      <freejoint/>
      <geom name="box" type="box" size="0.02 0.02 0.02" mass="0.05"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="world" body2="ball"/>
  </contact>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="ball_floor">
        <config key="geom1" value="floor"/>
        <config key="geom2" value="ball"/>
        <config key="stiffness" value="1e4,0.1"/>
        <config key="damping" value="2,2e-4"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
