<?xml version="1.0"?>
<!--
  A Karlsruhe-style foveated stereo head (after the public Simox model of the Karlsruhe Humanoid
  Head; Asfour et al., Humanoids 2008). Frames: x forward, y left, z up; metres and radians.
  Seven joints in the order the engine uses: neck_pitch, neck_roll, neck_yaw, head_tilt,
  eyes_tilt (common to both eyes), left_eye_pan, right_eye_pan.
  Each eye carries a foveal (narrow, 12 mm lens) camera above a peripheral (wide, 4 mm lens)
  camera, 25 mm apart, with parallel optical axes. Eye pan axes stand 46.5 mm either side of the
  mid-plane (baseline 93 mm). Camera frames *_optical follow OpenCV: x right, y down, z forward.
  Dimensions of the links are assumptions of this model; a user with another head describes it
  in a URDF of the same joint and link names.
-->
<robot name="karlsruhe_style_head">
  <link name="base_link"/>
  <link name="neck_pitch_link"/>
  <link name="neck_roll_link"/>
  <link name="neck_yaw_link"/>
  <link name="head_link"/>
  <link name="eyes_link"/>
  <link name="left_eye_link"/>
  <link name="right_eye_link"/>
  <link name="peripheral_left_optical"/>
  <link name="foveal_left_optical"/>
  <link name="peripheral_right_optical"/>
  <link name="foveal_right_optical"/>

  <joint name="neck_pitch" type="revolute">
    <parent link="base_link"/><child link="neck_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785398" upper="0.785398" velocity="1.0" effort="10"/>
  </joint>
  <joint name="neck_roll" type="revolute">
    <parent link="neck_pitch_link"/><child link="neck_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.785398" upper="0.785398" velocity="1.0" effort="10"/>
  </joint>
  <joint name="neck_yaw" type="revolute">
    <parent link="neck_roll_link"/><child link="neck_yaw_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398" upper="0.785398" velocity="1.2" effort="10"/>
  </joint>
  <joint name="head_tilt" type="revolute">
    <parent link="neck_yaw_link"/><child link="head_link"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785398" upper="0.785398" velocity="1.2" effort="10"/>
  </joint>
  <joint name="eyes_tilt" type="revolute">
    <parent link="head_link"/><child link="eyes_link"/>
    <origin xyz="0.06 0 0.10" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.523599" upper="0.785398" velocity="3.0" effort="1"/>
  </joint>
  <joint name="left_eye_pan" type="revolute">
    <parent link="eyes_link"/><child link="left_eye_link"/>
    <origin xyz="0 0.0465 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" velocity="4.0" effort="1"/>
  </joint>
  <joint name="right_eye_pan" type="revolute">
    <parent link="eyes_link"/><child link="right_eye_link"/>
    <origin xyz="0 -0.0465 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="0.523599" velocity="4.0" effort="1"/>
  </joint>

  <!-- Cameras: 20 mm in front of the pan axis; foveal 12.5 mm above, peripheral 12.5 mm below. -->
  <joint name="left_foveal_mount" type="fixed">
    <parent link="left_eye_link"/><child link="foveal_left_optical"/>
    <origin xyz="0.02 0 0.0125" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <joint name="left_peripheral_mount" type="fixed">
    <parent link="left_eye_link"/><child link="peripheral_left_optical"/>
    <origin xyz="0.02 0 -0.0125" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <joint name="right_foveal_mount" type="fixed">
    <parent link="right_eye_link"/><child link="foveal_right_optical"/>
    <origin xyz="0.02 0 0.0125" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <joint name="right_peripheral_mount" type="fixed">
    <parent link="right_eye_link"/><child link="peripheral_right_optical"/>
    <origin xyz="0.02 0 -0.0125" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
</robot>
