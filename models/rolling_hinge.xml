<!-- A 1-DoF rolling hinge: the cylindrical base of a free phalanx (radius 10 mm) rolls on the
     cylindrical head of a fixed metacarpal (radius 8 mm), both axes along world y. The relative
     curvature is singular along the axis, so the contact is type=hinge (c = 5): the springs block
     the three translations, the spin and the tilt of the axis; only the rolling about the
     cylinders' axis (y of the contact frame: hinge_axis=y, the chart's v direction) is free.
     An antagonistic tendon pair (flexor in front, x > 0; extensor behind) runs through a sheath
     on the metacarpal to the phalanx; their insertions are offset along the axis (+3 mm, -3 mm)
     so that they also load the blocked rotations. Each tendon's motor is an actuator with no
     force of its own: ctrl = q, the tendon-end displacement (m; q < 0 pulls).
     Units: m, kg, s, N; stiffness N/m and N m/rad, damping N s/m and N m s/rad. -->
<mujoco model="rolling_hinge">
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <light pos="0 0 1" dir="0 0 -1"/>
    <body name="metacarpal">
      <geom name="head" type="cylinder" pos="0 0 -0.008" quat="0.7071067811865476 -0.7071067811865476 0 0"
            size="0.008 0.006" contype="0" conaffinity="0" rgba="0.9 0.85 0.7 1"/>
      <geom name="metacarpal_shaft" type="capsule" pos="0 0 -0.03" size="0.006 0.015"
            contype="0" conaffinity="0" rgba="0.9 0.85 0.7 1"/>
      <site name="mc_flex" pos="0.008 0 -0.04"/>
      <site name="mc_flex_sheath" pos="0.012 0 -0.004"/>
      <site name="mc_ext" pos="-0.008 0 -0.04"/>
      <site name="mc_ext_sheath" pos="-0.012 0 -0.004"/>
    </body>
    <body name="phalanx">
      <joint name="phalanx_free" type="free"/>
      <geom name="base" type="cylinder" pos="0 0 0.010" quat="0.7071067811865476 -0.7071067811865476 0 0"
            size="0.010 0.006" density="1400" contype="0" conaffinity="0" rgba="0.9 0.85 0.7 1"/>
      <geom name="phalanx_shaft" type="capsule" pos="0 0 0.03" size="0.006 0.015" density="1400"
            contype="0" conaffinity="0" rgba="0.9 0.85 0.7 1"/>
      <site name="ph_flex" pos="0.011 0.003 0.018"/>
      <site name="ph_ext" pos="-0.011 -0.003 0.018"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="flexor"><site site="mc_flex"/><site site="mc_flex_sheath"/><site site="ph_flex"/></spatial>
    <spatial name="extensor"><site site="mc_ext"/><site site="mc_ext_sheath"/><site site="ph_ext"/></spatial>
  </tendon>
  <actuator>
    <general name="flexor_motor" tendon="flexor" gainprm="0" ctrllimited="true" ctrlrange="-0.005 0.005"/>
    <general name="extensor_motor" tendon="extensor" gainprm="0" ctrllimited="true" ctrlrange="-0.005 0.005"/>
  </actuator>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="mcp">
        <config key="geom1" value="head"/>
        <config key="geom2" value="base"/>
        <config key="type" value="hinge"/>
        <config key="hinge_axis" value="y"/>
        <config key="stiffness" value="1e4,5"/>
        <config key="damping" value="2,2e-3"/>
      </instance>
    </plugin>
    <plugin plugin="biomorph.tendon">
      <!-- k_t = 1000 N/m, preload 3 N, damping 1 N s/m -->
      <instance name="flexor">
        <config key="stiffness" value="1000"/>
        <config key="preload" value="3"/>
        <config key="damping" value="1"/>
        <config key="motor" value="flexor_motor"/>
      </instance>
      <instance name="extensor">
        <config key="stiffness" value="1000"/>
        <config key="preload" value="3"/>
        <config key="damping" value="1"/>
        <config key="motor" value="extensor_motor"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
