<!-- Test scene: a 20 g bead hangs from the world by a spatial tendon through two sites (one on
     the world, one on the bead) and swings. The plugin's tendon (k_t = 200 N/m, no preload, a
     motor) is compared with a MuJoCo position actuator on the same tendon with kp = k_t and a
     non-positive force range, driven with ctrl = L0 + q. Units: m, kg, s, N. -->
<mujoco model="tendon_actuator">
  <option timestep="1e-4" integrator="Euler"/>
  <worldbody>
    <site name="hook" pos="0 0 0.3"/>
    <body name="bead" pos="0.05 0 0.2">
      <freejoint/>
      <geom name="bead" type="sphere" size="0.01" mass="0.02" contype="0" conaffinity="0"/>
      <site name="eye" pos="0 0 0.01"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="string"><site site="hook"/><site site="eye"/></spatial>
  </tendon>
  <actuator>
    <general name="string_motor" tendon="string" gainprm="0"/>
    <position name="reference" tendon="string" kp="200" forcelimited="true" forcerange="-1e6 0"/>
  </actuator>
  <extension>
    <plugin plugin="biomorph.tendon">
      <instance name="string">
        <config key="stiffness" value="200"/>
        <config key="motor" value="string_motor"/>
      </instance>
    </plugin>
  </extension>
</mujoco>
