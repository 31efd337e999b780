<!-- A sphere rolling on a plane through one biomorph rolling contact (virtual spring).
     Units: m, kg, s, N; stiffness N/m and N m/rad, damping N s/m and N m s/rad.
     Sphere: R = 0.02 m, 30 g. The contact's surface frame on the sphere is turned so that the
     sphere chart's equator is the great circle the sphere rolls along when it turns about the
     world y axis (quat2 maps the chart's pole axis z onto the geom's y axis): the rolling path
     stays far from the chart's poles.
     The geoms keep condim="6" and their contype so that the same scene without the
     <extension> and the <exclude> rolls on MuJoCo's own soft contact
     (tests/plugin/sphere_rolling_test.cc compares the two); here the <exclude> keeps MuJoCo's
     contact between ball and floor out of the plugin's way. -->
<mujoco model="sphere_plane">
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <light pos="0 0 1" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 0.5 0.01" condim="6" friction="1 0.001 0.00001"/>
    <body name="ball" pos="0 0 0.02">
      <freejoint name="ball_free"/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03" condim="6"
            friction="1 0.001 0.00001"/>
    </body>
  </worldbody>
  <contact>
    <exclude body1="world" body2="ball"/>
  </contact>
  <extension>
    <plugin plugin="biomorph.contact">
      <!-- mu_t = 1e4 N/m (normal deflection under gravity 3e-5 m), mu_r = 0.1 N m/rad on the spin;
           damping d/mu >= timestep keeps explicit Euler dissipative. -->
      <instance name="ball_floor">
        <config key="geom1" value="floor"/>
        <config key="geom2" value="ball"/>
        <config key="quat2" value="0.5,-0.5,-0.5,-0.5"/>
        <config key="stiffness" value="1e4,0.1"/>
        <config key="damping" value="2,2e-4"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
