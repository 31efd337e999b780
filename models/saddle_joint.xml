<!-- A saddle joint (thesis chapter 4, the thumb's carpometacarpal joint): two saddle surfaces of
     revolution r(v) = r_c + a v^2 (r_c = 10 mm, a = 20 /m, length 16 mm), one on a fixed
     metacarpal (axis along world x), one on a free proximal bone (axis along world y), touching
     at the origin with their waists crossed. Relative curvature K1 + K~2 = (1/r_c - 2a) I = 60 /m
     (positive definite: a 2-DoF rolling contact). The proximal bone (about 13 g, 40 mm long) is held
     on by four elastic tendons with different preloads, so it settles slightly tilted under
     gravity and the tendons; the tendons' damping settles the rolling modes.
     Units: m, kg, s, N; stiffness N/m and N m/rad, damping N s/m and N m s/rad. -->
<mujoco model="saddle_joint">
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <light pos="0 0 1" dir="0 0 -1"/>
    <body name="metacarpal">
      <!-- saddle axis at z = -r_c along world x: quat1 turns the chart's axis z onto world x -->
      <geom name="metacarpal" type="capsule" pos="0 0 -0.03" size="0.008 0.02"
            contype="0" conaffinity="0" rgba="0.9 0.85 0.7 1"/>
      <site name="mc_px" pos="0.010 0 -0.03"/>
      <site name="mc_nx" pos="-0.010 0 -0.03"/>
      <site name="mc_py" pos="0 0.010 -0.03"/>
      <site name="mc_ny" pos="0 -0.010 -0.03"/>
    </body>
    <body name="proximal">
      <joint name="proximal_free" type="free"/>
      <!-- saddle axis at z = +r_c along world y: quat2 turns the chart's axis z onto world y -->
      <geom name="proximal" type="capsule" pos="0 0 0.0225" size="0.008 0.0175" density="1400"
            contype="0" conaffinity="0" rgba="0.9 0.85 0.7 1"/>
      <site name="pp_px" pos="0.008 0 0.02"/>
      <site name="pp_nx" pos="-0.008 0 0.02"/>
      <site name="pp_py" pos="0 0.008 0.02"/>
      <site name="pp_ny" pos="0 -0.008 0.02"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="t_px"><site site="mc_px"/><site site="pp_px"/></spatial>
    <spatial name="t_nx"><site site="mc_nx"/><site site="pp_nx"/></spatial>
    <spatial name="t_py"><site site="mc_py"/><site site="pp_py"/></spatial>
    <spatial name="t_ny"><site site="mc_ny"/><site site="pp_ny"/></spatial>
  </tendon>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="cmc">
        <config key="geom1" value="metacarpal"/>
        <config key="surface1" value="saddle"/>
        <config key="params1" value="0.01,20,0.016"/>
        <config key="pos1" value="0,0,0.02"/>
        <config key="quat1" value="0.7071067811865476,0,0.7071067811865476,0"/>
        <config key="geom2" value="proximal"/>
        <config key="surface2" value="saddle"/>
        <config key="params2" value="0.01,20,0.016"/>
        <config key="pos2" value="0,0,-0.0125"/>
        <config key="quat2" value="0.7071067811865476,-0.7071067811865476,0,0"/>
        <config key="stiffness" value="5e3,0.05"/>
        <config key="damping" value="2,1e-4"/>
      </instance>
    </plugin>
    <plugin plugin="biomorph.tendon">
      <!-- k_t = 500 N/m, preloads 1.0 .. 1.6 N, damping 2 N s/m -->
      <instance name="t_px">
        <config key="stiffness" value="500"/>
        <config key="preload" value="1.0"/>
        <config key="damping" value="2"/>
      </instance>
      <instance name="t_nx">
        <config key="stiffness" value="500"/>
        <config key="preload" value="1.6"/>
        <config key="damping" value="2"/>
      </instance>
      <instance name="t_py">
        <config key="stiffness" value="500"/>
        <config key="preload" value="1.2"/>
        <config key="damping" value="2"/>
      </instance>
      <instance name="t_ny">
        <config key="stiffness" value="500"/>
        <config key="preload" value="1.4"/>
        <config key="damping" value="2"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
