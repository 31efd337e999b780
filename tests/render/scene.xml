<!-- Test scene for tests/render: a red sphere in front of a fixed camera above a grey plane,
     a blue box in the upper part of the view (to check the vertical flip), a green tendon on the
     right. Offscreen size 320x240. -->
<mujoco model="render_test_scene">
  <visual>
    <global offwidth="320" offheight="240"/>
    <quality offsamples="4" shadowsize="1024"/>
  </visual>
  <worldbody>
    <light name="sun" pos="0 -1 2" dir="0 0.5 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.5 0.5 0.5 1"/>
    <!-- camera 1.2 m in front of the sphere, looking along +y; image up = world z -->
    <camera name="front" pos="0 -1.2 0.25" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <camera name="top" pos="0 0 3" xyaxes="1 0 0 0 1 0"/>
    <geom name="marker" type="box" pos="-0.25 0 0.6" size="0.06 0.06 0.06" rgba="0.1 0.2 0.9 1"/>
    <site name="anchor_low" pos="0.4 0 0.05" size="0.01"/>
    <site name="anchor_high" pos="0.4 0 0.45" size="0.01"/>
    <body name="ball" pos="0 0 0.25">
      <freejoint name="ball_free"/>
      <geom name="ball" type="sphere" size="0.1" rgba="0.9 0.1 0.1 1" mass="1"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="cord" width="0.012" rgba="0.1 0.8 0.1 1">
      <site site="anchor_low"/>
      <site site="anchor_high"/>
    </spatial>
  </tendon>
</mujoco>
