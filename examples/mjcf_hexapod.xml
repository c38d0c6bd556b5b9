<mujoco model="mjcf_hexapod">
  <!-- A small hexapod written for freegait's importer tests: coxa axes that flip sign
       from side to side, tilted joint frames, a fixed bracket link between femur and
       tibia, a foot site, and legs listed out of ring order. Angles in degrees. -->
  <compiler angle="degree"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <light pos="0 0 2"/>
    <body name="chassis" pos="0 0 0.2">
      <freejoint/>
      <geom type="box" size="0.12 0.07 0.02" mass="1.2"/>
      <body name="lf_hip" pos="0.1 0.07 0" euler="0 0 40">
        <joint name="lf_yaw" axis="0 0 1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.01" mass="0.03"/>
        <body name="lf_thigh" pos="0.04 0 0" euler="90 0 0">
          <joint name="lf_pitch" axis="0 0 -1" range="-80 80"/>
          <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.009" mass="0.05"/>
          <body name="lf_bracket" pos="0.08 0 0" euler="0 0 -30">
            <geom type="box" size="0.01 0.01 0.01" mass="0.01"/>
            <body name="lf_shin" pos="0.005 0 0">
              <joint name="lf_knee" axis="0 0 -1" range="10 150"/>
              <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.007" mass="0.03"/>
              <site name="lf_foot" pos="0.12 0 0" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rf_hip" pos="0.1 -0.07 0" euler="0 0 -40">
        <joint name="rf_yaw" axis="0 0 -1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.01" mass="0.03"/>
        <body name="rf_thigh" pos="0.04 0 0" euler="90 0 0">
          <joint name="rf_pitch" axis="0 0 1" range="-80 80"/>
          <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.009" mass="0.05"/>
          <body name="rf_bracket" pos="0.08 0 0" euler="0 0 -30">
            <geom type="box" size="0.01 0.01 0.01" mass="0.01"/>
            <body name="rf_shin" pos="0.005 0 0">
              <joint name="rf_knee" axis="0 0 1" range="-150 -10"/>
              <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.007" mass="0.03"/>
              <site name="rf_foot" pos="0.12 0 0" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
      <body name="lm_hip" pos="0.0 0.07 0" euler="0 0 90">
        <joint name="lm_yaw" axis="0 0 1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.01" mass="0.03"/>
        <body name="lm_thigh" pos="0.04 0 0" euler="90 0 0">
          <joint name="lm_pitch" axis="0 0 -1" range="-80 80"/>
          <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.009" mass="0.05"/>
          <body name="lm_bracket" pos="0.08 0 0" euler="0 0 -30">
            <geom type="box" size="0.01 0.01 0.01" mass="0.01"/>
            <body name="lm_shin" pos="0.005 0 0">
              <joint name="lm_knee" axis="0 0 -1" range="10 150"/>
              <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.007" mass="0.03"/>
              <site name="lm_foot" pos="0.12 0 0" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rm_hip" pos="0.0 -0.07 0" euler="0 0 -90">
        <joint name="rm_yaw" axis="0 0 -1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.01" mass="0.03"/>
        <body name="rm_thigh" pos="0.04 0 0" euler="90 0 0">
          <joint name="rm_pitch" axis="0 0 1" range="-80 80"/>
          <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.009" mass="0.05"/>
          <body name="rm_bracket" pos="0.08 0 0" euler="0 0 -30">
            <geom type="box" size="0.01 0.01 0.01" mass="0.01"/>
            <body name="rm_shin" pos="0.005 0 0">
              <joint name="rm_knee" axis="0 0 1" range="-150 -10"/>
              <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.007" mass="0.03"/>
              <site name="rm_foot" pos="0.12 0 0" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
      <body name="lr_hip" pos="-0.1 0.07 0" euler="0 0 140">
        <joint name="lr_yaw" axis="0 0 1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.01" mass="0.03"/>
        <body name="lr_thigh" pos="0.04 0 0" euler="90 0 0">
          <joint name="lr_pitch" axis="0 0 -1" range="-80 80"/>
          <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.009" mass="0.05"/>
          <body name="lr_bracket" pos="0.08 0 0" euler="0 0 -30">
            <geom type="box" size="0.01 0.01 0.01" mass="0.01"/>
            <body name="lr_shin" pos="0.005 0 0">
              <joint name="lr_knee" axis="0 0 -1" range="10 150"/>
              <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.007" mass="0.03"/>
              <site name="lr_foot" pos="0.12 0 0" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rr_hip" pos="-0.1 -0.07 0" euler="0 0 -140">
        <joint name="rr_yaw" axis="0 0 -1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.01" mass="0.03"/>
        <body name="rr_thigh" pos="0.04 0 0" euler="90 0 0">
          <joint name="rr_pitch" axis="0 0 1" range="-80 80"/>
          <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.009" mass="0.05"/>
          <body name="rr_bracket" pos="0.08 0 0" euler="0 0 -30">
            <geom type="box" size="0.01 0.01 0.01" mass="0.01"/>
            <body name="rr_shin" pos="0.005 0 0">
              <joint name="rr_knee" axis="0 0 1" range="-150 -10"/>
              <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.007" mass="0.03"/>
              <site name="rr_foot" pos="0.12 0 0" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="lf_yaw"/>
  </actuator>
</mujoco>
