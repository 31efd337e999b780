<!-- A prolate spheroid (equatorial radius 15 mm, polar semi-axis 25 mm, about 24 g) lying on its
     side on a plane, through one biomorph rolling contact. It starts tilted by 0.3 rad about the
     world y axis (contact on the spheroid's meridian, away from the equator: non-zero torsion),
     rocks, and settles through the free joint's small damping (the spring does not resist
     rolling, by design). The default surface of an ellipsoid geom with two equal sizes is the
     spheroid, its chart's axis of revolution being the geom's z.
     Units: m, kg, s, N; stiffness N/m and N m/rad, damping N s/m and N m s/rad. -->
<mujoco model="ellipsoid_plane">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <light pos="0 0 1" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0.5 0.5 0.01"/>
    <!-- Height of the centre for the 0.3 rad tilt about y: the support function of the spheroid
         in the direction of gravity, sqrt(a^2 cos^2(0.3) + c^2 sin^2(0.3)) with the polar axis
         tilted from the horizontal; the contact point is found by the plugin. -->
    <body name="egg" pos="0 0 0.0161224340" euler="0 1.2707963268 0">
      <!-- damping per dof: 1e-4 N s/m on translation, 1e-4 N m s/rad on rotation -->
      <joint name="egg_free" type="free" damping="1e-4"/>
      <geom name="egg" type="ellipsoid" size="0.015 0.015 0.025" density="1000"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="egg_floor">
        <config key="geom1" value="floor"/>
        <config key="geom2" value="egg"/>
        <config key="stiffness" value="1e4,0.1"/>
        <config key="damping" value="2,2e-4"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
