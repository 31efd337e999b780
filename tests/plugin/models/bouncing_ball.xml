<!-- Test scene for the contact options: a 30 g ball (R = 20 mm) on the floor through a
     unilateral contact; tests toss it up (it separates and lands again) or push it sideways
     (with slip=true it slides). Units: m, kg, s, N. -->
<mujoco model="bouncing_ball">
  <option timestep="1e-4" integrator="Euler"/>
  <size nuserdata="42"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01" contype="0" conaffinity="0"/>
    <body name="ball" pos="0 0 0.02">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <custom>
    <text name="biomorph:contact:ball_floor"
          data="geom1=floor geom2=ball quat2=0.5,-0.5,-0.5,-0.5 stiffness=1e4,0.1 damping=2,2e-4 unilateral=true @SLIP@"/>
  </custom>
</mujoco>
