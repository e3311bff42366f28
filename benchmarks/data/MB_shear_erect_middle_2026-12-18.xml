<mujoco model="seatmodel_MB_shear_erect_middle">
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.001" gravity="0 0 -9.80665" integrator="Euler" jacobian="dense" tolerance="1e-10" iterations="50" ls_iterations="20" cone="pyramidal" noslip_iterations="4">
    <flag warmstart="enable" autoreset="disable" />
  </option>
  <size memory="20M" />
  <visual>
    <global offwidth="960" offheight="720" />
  </visual>
  <asset>
    <material name="skin" rgba="0.85 0.68 0.55 1" />
    <material name="seat" rgba="0.25 0.3 0.4 1" />
    <material name="contact" rgba="0.9 0.45 0.3 0.6" />
  </asset>
  <default>
    <geom contype="0" conaffinity="0" group="1" />
  </default>
  <worldbody>
    <light pos="1.5 -1.5 2.5" dir="-0.5 0.5 -1" diffuse="0.8 0.8 0.8" />
    <camera name="side" pos="0.45 -2.3 0.45" xyaxes="1 0 0 0 0.2 1" />
    <site name="world_ref" pos="0 0 0" size="0.005" />
    <body name="seat" pos="0 0 0" gravcomp="1">
      <freejoint name="seat_free" />
      <inertial pos="0 0 0" mass="1e+08" diaginertia="100000000 100000000 100000000" />
      <site name="seat_ref" pos="0 0 0" size="0.01" rgba="1 0 0 1" />
      <body name="pan" pos="0 0 0">
        <geom name="pan_frame" type="box" size="0.26 0.25 0.03" pos="0.266793078 0 -0.00463181643" quat="0.994521895 0 -0.104528463 0" material="seat" rgba="0.2 0.22 0.28 1" />
        <body name="pan_buttock_l" pos="0.114076166 0.0552843194 0.0242476376" quat="0.994521895 0 -0.104528463 0" gravcomp="1">
          <joint name="pan_buttock_l_tz" type="slide" axis="0 0 1" stiffness="33916.7941" damping="184.885305" />
          <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3" />
          <geom name="pan_buttock_l" type="box" size="0.1 0.07 0.01" pos="0 0 -0.01" material="seat" />
        </body>
        <body name="pan_buttock_r" pos="0.114076166 -0.0552843194 0.0242476376" quat="0.994521895 0 -0.104528463 0" gravcomp="1">
          <joint name="pan_buttock_r_tz" type="slide" axis="0 0 1" stiffness="33916.7941" damping="184.885305" />
          <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3" />
          <geom name="pan_buttock_r" type="box" size="0.1 0.07 0.01" pos="0 0 -0.01" material="seat" />
        </body>
        <body name="pan_thigh_l" pos="0.361980445 0.0854394026 0.0769413189" quat="0.994521895 0 -0.104528463 0" gravcomp="1">
          <joint name="pan_thigh_l_tz" type="slide" axis="0 0 1" stiffness="27750.1043" damping="151.269795" />
          <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3" />
          <geom name="pan_thigh_l" type="box" size="0.16 0.07 0.01" pos="0 0 -0.01" material="seat" />
        </body>
        <body name="pan_thigh_r" pos="0.361980445 -0.0854394026 0.0769413189" quat="0.994521895 0 -0.104528463 0" gravcomp="1">
          <joint name="pan_thigh_r_tz" type="slide" axis="0 0 1" stiffness="27750.1043" damping="151.269795" />
          <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3" />
          <geom name="pan_thigh_r" type="box" size="0.16 0.07 0.01" pos="0 0 -0.01" material="seat" />
        </body>
      </body>
      <body name="backrest" pos="0 0 0">
        <geom name="backrest_frame" type="box" size="0.22 0.25 0.03" pos="-0.138044482 0 0.181504052" quat="0 0.559192903 0 0.829037573" material="seat" rgba="0.2 0.22 0.28 1" />
        <body name="back_lumbar_back" pos="-0.119560704 8.04956763e-07 0.29435641" quat="0 0.547114067 0 0.837058061" gravcomp="1">
          <joint name="back_lumbar_back_tz" type="slide" axis="0 0 1" stiffness="49721.8972" damping="1455.50695" />
          <joint name="back_lumbar_back_tilt" type="hinge" axis="1 0 0" stiffness="1056.26848" damping="33.6009163" />
          <inertial pos="0 0 -0.01" mass="2" diaginertia="0.00976618099 0.00173333333 0.011366181" />
          <geom name="back_lumbar_back" type="box" size="0.05 0.120620361 0.01" pos="0 0 -0.01" material="seat" />
        </body>
        <body name="back_midback" pos="-0.16415073 -4.52269244e-07 0.404247787" quat="0 0.273640158 0 0.961832139" gravcomp="1">
          <joint name="back_midback_tz" type="slide" axis="0 0 1" stiffness="14019.3411" damping="401.15199" />
          <joint name="back_midback_tilt" type="hinge" axis="1 0 0" stiffness="271.989027" damping="10.6044872" />
          <inertial pos="0 0 -0.01" mass="2" diaginertia="0.0123426053 0.00173333333 0.0139426053" />
          <geom name="back_midback" type="box" size="0.05 0.135697855 0.01" pos="0 0 -0.01" material="seat" />
        </body>
        <site name="rst_back_lumbar_back_y_ref" pos="-0.120427158 8.04956763e-07 0.30079355" quat="0.707106781 0 0 0.707106781" size="0.006" />
        <site name="rst_back_lumbar_back_z_ref" pos="-0.117921351 0 0.295074722" quat="0 0.547114067 0 0.837058061" size="0.006" />
        <site name="rst_back_lumbar_back_torsion_ref" pos="-0.120427158 0 0.30079355" quat="0.978757498 0 -0.205021364 0" size="0.006" />
        <site name="rst_back_midback_y_ref" pos="-0.166814967 -4.52269244e-07 0.407371886" quat="0.707106781 0 0 0.707106781" size="0.006" />
        <site name="rst_back_midback_z_ref" pos="-0.163490736 0 0.405313827" quat="0 0.273640158 0 0.961832139" size="0.006" />
        <site name="rst_back_midback_torsion_ref" pos="-0.166814967 0 0.407371886" quat="0.873610839 0 -0.486625217 0" size="0.006" />
      </body>
      <body name="floor" pos="0 0 0">
        <geom name="floor" type="box" size="0.35 0.35 0.02" pos="0.55 0 -0.284389693" material="seat" />
      </body>
      <site name="rst_thigh_l_x_ref" pos="0.346803041 0.0854394026 0.0763095283" quat="0.994521895 0 -0.104528463 0" size="0.006" />
      <site name="rst_thigh_l_y_ref" pos="0.34714348 0.0854366519 0.076381891" quat="0.707106781 0 0 0.707106781" size="0.006" />
      <site name="rst_thigh_r_x_ref" pos="0.346799417 -0.0854394026 0.0763087582" quat="0.994521895 0 -0.104528463 0" size="0.006" />
      <site name="rst_thigh_r_y_ref" pos="0.34714348 -0.0854421532 0.076381891" quat="0.707106781 0 0 0.707106781" size="0.006" />
      <site name="rst_pelvis_x_ref" pos="0.100245873 0 0.0236776237" quat="0.994521895 0 -0.104528463 0" size="0.006" />
      <site name="rst_pelvis_y_ref" pos="0.101329066 4.93375841e-07 0.0239078634" quat="0.707106781 0 0 0.707106781" size="0.006" />
    </body>
    <body name="pelvis" pos="0.124074681 0 0.124587126" quat="0.984807753 0 -0.173648178 0">
      <freejoint name="pelvis_free" />
      <inertial pos="-0.0100516944 0 0.0568970635" mass="8.3775" diaginertia="0.0545525798 0.0679614016 0.0619139194" />
      <geom type="capsule" size="0.110569" fromto="-0.0201033889 0.070361861 0.0502584721 -0.0201033889 -0.070361861 0.0502584721" material="skin" mass="0" />
      <body name="lumbar" pos="-0.0502584721 0 0.146453188" quat="0.999847695 0 -0.0174524064 0">
        <joint name="l5_ry" type="hinge" axis="0 1 0" stiffness="150" damping="12" armature="0.002" />
        <joint name="l5_rx" type="hinge" axis="1 0 0" stiffness="150" damping="12" armature="0.002" />
        <joint name="spine_tz" type="slide" axis="0 0 1" stiffness="254137.801" damping="2181.60967" armature="0.02" />
        <inertial pos="0.0301550833 0 0.119137708" mass="7.3485" diaginertia="0.0505788966 0.0801061536 0.0755202656" />
        <geom type="capsule" size="0.100517" fromto="0.0201033889 0 0.0502584721 0.0201033889 0 0.186458932" material="skin" mass="0" />
        <body name="viscera" pos="0.0603101666 0 0.0974763067" quat="1 0 0 0">
          <joint name="viscera_tz" type="slide" axis="0 0 1" stiffness="31099.9172" damping="263.872253" armature="0.02" />
          <inertial pos="0 0 0" mass="4.899" diaginertia="0.0337192644 0.0534041024 0.0503468437" />
          <geom type="sphere" size="0.0703619" pos="0 0 0" material="skin" mass="0" />
        </body>
        <body name="thorax" pos="-2.77555756e-17 0 0.216614015" quat="0.999847695 0 0.0174524064 0">
          <joint name="t12_ry" type="hinge" axis="0 1 0" stiffness="150" damping="10" armature="0.002" />
          <joint name="t12_rx" type="hinge" axis="1 0 0" stiffness="150" damping="10" armature="0.002" />
          <joint name="t12_rz" type="hinge" axis="0 0 1" stiffness="150" damping="10" armature="0.002" />
          <inertial pos="0.0402067777 0 0.119242246" mass="11.97" diaginertia="0.072635922 0.180661575 0.15304198" />
          <geom type="capsule" size="0.130672" fromto="0.0301550833 0 0.0603101666 0.0100516944 0 0.172989661" material="skin" mass="0" />
          <body name="neck" pos="-2.77555756e-17 0 0.243351522" quat="0.984807753 0 0.173648178 0">
            <joint name="c7_ry" type="hinge" axis="0 1 0" stiffness="15" damping="1.5" armature="0.002" />
            <joint name="c7_rx" type="hinge" axis="1 0 0" stiffness="15" damping="1.5" armature="0.002" />
            <inertial pos="0 0 0.0452326249" mass="1.041" diaginertia="0.0061575142 0.00569730633 0.00422732199" />
            <geom type="capsule" size="0.0452326" fromto="0 0 0 0 0 0.0904652499" material="skin" mass="0" />
            <body name="head" pos="0 0 0.0904652499" quat="0.999048222 0 0.0436193874 0">
              <joint name="c0_ry" type="hinge" axis="0 1 0" stiffness="8" damping="0.8" armature="0.002" />
              <joint name="c0_rx" type="hinge" axis="1 0 0" stiffness="8" damping="0.8" armature="0.002" />
              <joint name="c0_rz" type="hinge" axis="0 0 1" stiffness="8" damping="0.8" armature="0.002" />
              <inertial pos="0.0251292361 0 0.0552843194" mass="4.164" diaginertia="0.0246300568 0.0227892253 0.016909288" />
              <geom type="sphere" size="0.0954911" pos="0.0251292361 0 0.0552843194" material="skin" mass="0" />
              <site name="head" pos="0.0251292361 0 0.0552843194" size="0.012" rgba="0 0.6 1 1" />
              <site name="head_ctrl" pos="0.0251292361 0 0.0552843194" size="0.005" />
            </body>
          </body>
          <body name="arm_l" pos="-0.0100516944 0.175904652 0.203144744" quat="0.984807753 0 0.173648178 0">
            <joint name="shoulder_l_ry" type="hinge" axis="0 1 0" stiffness="10" damping="1" armature="0.002" />
            <inertial pos="0.107644982 -0.00868206357 -0.232871803" mass="3.705" diaginertia="0.0189293398 0.0213527366 0.00592003994" />
            <geom type="capsule" size="0.0402068" fromto="0 0 0 0.0491695637 0 -0.278854453" material="skin" mass="0" />
            <geom type="capsule" size="0.0351809" fromto="0.0491695637 0 -0.278854453 0.358795673 -0.0384658242 -0.361818518" material="skin" mass="0" />
          </body>
          <body name="arm_r" pos="-0.0100516944 -0.175904652 0.203144744" quat="0.984807753 0 0.173648178 0">
            <joint name="shoulder_r_ry" type="hinge" axis="0 1 0" stiffness="10" damping="1" armature="0.002" />
            <inertial pos="0.107644982 0.00868206357 -0.232871803" mass="3.705" diaginertia="0.0189293398 0.0213527366 0.00592003994" />
            <geom type="capsule" size="0.0402068" fromto="0 0 0 0.0491695637 0 -0.278854453" material="skin" mass="0" />
            <geom type="capsule" size="0.0351809" fromto="0.0491695637 0 -0.278854453 0.358795673 0.0384658242 -0.361818518" material="skin" mass="0" />
          </body>
          <geom type="capsule" size="0.0552843" fromto="-0.0753877082 0.0804135554 0.0365027283 -0.0753877082 -0.0804135554 0.0365027283" name="midback" material="contact" mass="0" group="3" />
          <geom type="capsule" size="0.0603102" fromto="-0.0804135554 0.0904652499 0.150877944 -0.0804135554 -0.0904652499 0.150877944" name="upperback" material="contact" mass="0" group="3" />
          <site name="trunk" pos="-2.77555756e-17 0 0.243351522" size="0.012" rgba="0 0.6 1 1" />
          <site name="rst_back_midback_y" pos="-0.118810579 0 0.00228562355" quat="0.69636424 0.122787804 0.122787804 0.69636424" size="0.006" />
          <site name="rst_back_midback_z" pos="-0.118810579 0 0.00228562355" quat="0 0.436503347 0 0.899702633" size="0.006" />
          <site name="rst_back_midback_torsion" pos="-0.118810579 0 0.00228562355" quat="0.94484031 0 -0.327531356 0" size="0.006" />
        </body>
        <geom type="capsule" size="0.0502585" fromto="-0.0653360138 0.070361861 0.108307007 -0.0653360138 -0.070361861 0.108307007" name="lumbar_back" material="contact" mass="0" group="3" />
        <site name="rst_back_lumbar_back_y" pos="-0.115573356 0 0.106849785" quat="0.694115238 0.134922335 0.134922335 0.694115238" size="0.006" />
        <site name="rst_back_lumbar_back_z" pos="-0.115573356 0 0.106849785" quat="0 0.696780249 0 0.717284661" size="0.006" />
        <site name="rst_back_lumbar_back_torsion" pos="-0.115573356 0 0.106849785" quat="0.999894887 0 -0.014498809 0" size="0.006" />
      </body>
      <body name="thigh_l" pos="0 0.0854394026 0" quat="0.656059029 0 0.75470958 0">
        <joint name="hip_l_ry" type="hinge" axis="0 1 0" stiffness="60" damping="6" armature="0.002" />
        <joint name="hip_l_rx" type="hinge" axis="1 0 0" stiffness="60" damping="6" armature="0.002" />
        <inertial pos="1.38777878e-17 0 0.17378465" mass="10.62" diaginertia="0.207029067 0.207029067 0.0424631362" />
        <geom type="capsule" size="0.0753877" fromto="0 0 0 6.9388939e-17 0 0.424382539" material="skin" mass="0" />
        <body name="leg_l" pos="6.9388939e-17 0 0.424382539" quat="0.79863551 0 0.601815023 0">
          <joint name="knee_l_ry" type="hinge" axis="0 1 0" stiffness="30" damping="3" armature="0.002" />
          <inertial pos="-0.00826200796 1.38777878e-17 0.269640521" mass="4.275" diaginertia="0.0446426608 0.0426453515 0.00768133832" />
          <geom type="capsule" size="0.0502585" fromto="0 0 0 8.32667268e-17 0 0.442576106" material="skin" mass="0" />
          <geom type="capsule" size="0.0301551" fromto="0.0614548934 0 0.472513324 -0.107172375 0 0.562174033" name="foot_l" material="contact" mass="0" group="3" />
        </body>
        <geom type="capsule" size="0.0703619" fromto="0.0247061609 0 0.106095635 0.0247061609 0 0.339506031" name="thigh_l" material="contact" mass="0" group="3" />
        <site name="knee_l" pos="6.9388939e-17 0 0.424382539" size="0.012" rgba="0 0.6 1 1" />
        <site name="rst_thigh_l_x" pos="0.0935304464 0 0.208171779" quat="0.707106781 0 -0.707106781 0" size="0.006" />
        <site name="rst_thigh_l_y" pos="0.0935304464 0 0.208171779" quat="0.549525179 -0.444996716 -0.444996716 0.549525179" size="0.006" />
      </body>
      <body name="thigh_r" pos="0 -0.0854394026 0" quat="0.656059029 0 0.75470958 0">
        <joint name="hip_r_ry" type="hinge" axis="0 1 0" stiffness="60" damping="6" armature="0.002" />
        <joint name="hip_r_rx" type="hinge" axis="1 0 0" stiffness="60" damping="6" armature="0.002" />
        <inertial pos="1.38777878e-17 0 0.17378465" mass="10.62" diaginertia="0.207029067 0.207029067 0.0424631362" />
        <geom type="capsule" size="0.0753877" fromto="0 0 0 6.9388939e-17 0 0.424382539" material="skin" mass="0" />
        <body name="leg_r" pos="6.9388939e-17 0 0.424382539" quat="0.79863551 0 0.601815023 0">
          <joint name="knee_r_ry" type="hinge" axis="0 1 0" stiffness="30" damping="3" armature="0.002" />
          <inertial pos="-0.00826200796 -1.38777878e-17 0.269640521" mass="4.275" diaginertia="0.0446426608 0.0426453515 0.00768133832" />
          <geom type="capsule" size="0.0502585" fromto="0 0 0 8.32667268e-17 0 0.442576106" material="skin" mass="0" />
          <geom type="capsule" size="0.0301551" fromto="0.0614548934 0 0.472513324 -0.107172375 0 0.562174033" name="foot_r" material="contact" mass="0" group="3" />
        </body>
        <geom type="capsule" size="0.0703619" fromto="0.0247061609 0 0.106095635 0.0247061609 0 0.339506031" name="thigh_r" material="contact" mass="0" group="3" />
        <site name="knee_r" pos="6.9388939e-17 0 0.424382539" size="0.012" rgba="0 0.6 1 1" />
        <site name="rst_thigh_r_x" pos="0.0935304464 0 0.208171779" quat="0.707106781 0 -0.707106781 0" size="0.006" />
        <site name="rst_thigh_r_y" pos="0.0935304464 0 0.208171779" quat="0.549525179 -0.444996716 -0.444996716 0.549525179" size="0.006" />
      </body>
      <geom type="sphere" size="0.0603102" pos="-0.0351809305 0.0552843194 -0.0301550833" name="buttock_l" material="contact" mass="0" group="3" />
      <geom type="sphere" size="0.0603102" pos="-0.0351809305 -0.0552843194 -0.0301550833" name="buttock_r" material="contact" mass="0" group="3" />
      <geom type="capsule" size="0.0452326" fromto="-0.105542791 0.0603101666 0.070361861 -0.105542791 -0.0603101666 0.070361861" name="sacrum" material="contact" mass="0" group="3" />
      <site name="pelvis" pos="-0.100516944 0 0.0603101666" size="0.012" rgba="0 0.6 1 1" />
      <site name="rst_pelvis_x" pos="-0.0558082223 0 -0.0868281018" quat="0.99756405 0 0.0697564737 0" size="0.006" />
      <site name="rst_pelvis_y" pos="-0.0558082223 0 -0.0868281018" quat="0.69636424 0.122787804 0.122787804 0.69636424" size="0.006" />
    </body>
    <site name="head_space_ref" pos="-0.107766978 0 0.817884381" quat="0.999048222 0 0.0436193874 0" size="0.005" />
  </worldbody>
  <contact>
    <pair name="buttock_l-pan_buttock_l" geom1="buttock_l" geom2="pan_buttock_l" condim="1" friction="1e-06 1e-06 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="buttock_r-pan_buttock_r" geom1="buttock_r" geom2="pan_buttock_r" condim="1" friction="1e-06 1e-06 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="lumbar_back-back_lumbar_back" geom1="lumbar_back" geom2="back_lumbar_back" condim="1" friction="1e-06 1e-06 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="midback-back_midback" geom1="midback" geom2="back_midback" condim="1" friction="1e-06 1e-06 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="thigh_l-pan_thigh_l" geom1="thigh_l" geom2="pan_thigh_l" condim="1" friction="1e-06 1e-06 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="foot_l-floor" geom1="foot_l" geom2="floor" condim="3" friction="1.2 1.2 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="thigh_r-pan_thigh_r" geom1="thigh_r" geom2="pan_thigh_r" condim="1" friction="1e-06 1e-06 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
    <pair name="foot_r-floor" geom1="foot_r" geom2="floor" condim="3" friction="1.2 1.2 0.005 0.0001 0.0001" solref="0.004 1" solreffriction="0.005 1" solimp="0.95 0.99 0.001 0.5 2" />
  </contact>
  <custom>
    <numeric name="settle_floor_load_foot_l" data="-9.66159736 -0.00447766854" />
    <numeric name="settle_floor_load_foot_r" data="-9.65690447 -0.0044767374" />
  </custom>
  <tendon>
    <fixed name="couple_lumbar_back_midback_normal" stiffness="49787.7614" damping="1413.60673">
      <joint joint="back_lumbar_back_tz" coef="1" />
      <joint joint="back_midback_tz" coef="-0.530994418" />
    </fixed>
    <fixed name="couple_lumbar_back_midback_tilt" stiffness="1189.42732" damping="33.8870462">
      <joint joint="back_lumbar_back_tilt" coef="1" />
      <joint joint="back_midback_tilt" coef="-0.507444478" />
    </fixed>
  </tendon>
  <actuator>
    <motor name="drive_x" site="seat_ref" gear="100000000 0 0 0 0 0" />
    <motor name="drive_y" site="seat_ref" gear="0 100000000 0 0 0 0" />
    <motor name="drive_z" site="seat_ref" gear="0 0 100000000 0 0 0" />
    <motor name="drive_rx" site="seat_ref" gear="0 0 0 100000000 0 0" />
    <motor name="drive_ry" site="seat_ref" gear="0 0 0 0 100000000 0" />
    <motor name="drive_rz" site="seat_ref" gear="0 0 0 0 0 100000000" />
    <general name="restraint_thigh_l_x" site="rst_thigh_l_x" refsite="rst_thigh_l_x_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="3.07045071 -9536.19717 -79.1476625" />
    <general name="restraint_thigh_l_y" site="rst_thigh_l_y" refsite="rst_thigh_l_y_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="0.0227757488 -7447.15856 -4.5212271" />
    <general name="restraint_thigh_r_x" site="rst_thigh_r_x" refsite="rst_thigh_r_x_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="3.10313138 -9536.19717 -79.1476625" />
    <general name="restraint_thigh_r_y" site="rst_thigh_r_y" refsite="rst_thigh_r_y_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="0.0227740564 -7447.15856 -4.5212271" />
    <general name="restraint_pelvis_x" site="rst_pelvis_x" refsite="rst_pelvis_x_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="23.8769936 -17101.7067 -102.05113" />
    <general name="restraint_pelvis_y" site="rst_pelvis_y" refsite="rst_pelvis_y_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="-0.00998987862 -19842.7789 -126.938859" />
    <general name="restraint_back_lumbar_back_y" site="rst_back_lumbar_back_y" refsite="rst_back_lumbar_back_y_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="-0.015346235 -29912.9321 -1014.60954" />
    <general name="restraint_back_lumbar_back_z" site="rst_back_lumbar_back_z" refsite="rst_back_lumbar_back_z_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="-0.152408046 -35979.2762 -1350.85108" />
    <general name="restraint_back_lumbar_back_torsion" site="rst_back_lumbar_back_torsion" refsite="rst_back_lumbar_back_torsion_ref" gear="0 0 0 1 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="0 -979.158133 -46.7505905" />
    <general name="restraint_back_midback_y" site="rst_back_midback_y" refsite="rst_back_midback_y_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="-0.0112886927 -8796.99258 -401.805673" />
    <general name="restraint_back_midback_z" site="rst_back_midback_z" refsite="rst_back_midback_z_ref" gear="1 0 0 0 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="-0.186568246 -14241.8693 -633.146209" />
    <general name="restraint_back_midback_torsion" site="rst_back_midback_torsion" refsite="rst_back_midback_torsion_ref" gear="0 0 0 1 0 0" gaintype="fixed" gainprm="0" biastype="affine" biasprm="0 -360.371867 -17.2243318" />
    <dcmotor name="pid_l5_ry" joint="l5_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="500 300 40 0 0 0" />
    <dcmotor name="pid_l5_rx" joint="l5_rx" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="500 300 40 0 0 0" />
    <dcmotor name="pid_t12_ry" joint="t12_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="400 250 30 0 0 0" />
    <dcmotor name="pid_t12_rx" joint="t12_rx" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="400 250 30 0 0 0" />
    <dcmotor name="pid_t12_rz" joint="t12_rz" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="400 250 30 0 0 0" />
    <dcmotor name="pid_c7_ry" joint="c7_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="40 25 3 0 0 0" />
    <dcmotor name="pid_c7_rx" joint="c7_rx" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="40 25 3 0 0 0" />
    <dcmotor name="pid_c0_ry" joint="c0_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="25 15 2 0 0 0" />
    <dcmotor name="pid_c0_rx" joint="c0_rx" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="25 15 2 0 0 0" />
    <dcmotor name="pid_c0_rz" joint="c0_rz" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="25 15 2 0 0 0" />
    <dcmotor name="pid_shoulder_l_ry" joint="shoulder_l_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="20 10 1.5 0 0 0" />
    <dcmotor name="pid_shoulder_r_ry" joint="shoulder_r_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="20 10 1.5 0 0 0" />
    <dcmotor name="pid_hip_l_ry" joint="hip_l_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="150 0 10 0 0 0" />
    <dcmotor name="pid_hip_l_rx" joint="hip_l_rx" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="150 0 10 0 0 0" />
    <dcmotor name="pid_knee_l_ry" joint="knee_l_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="60 0 4 0 0 0" />
    <dcmotor name="pid_hip_r_ry" joint="hip_r_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="150 0 10 0 0 0" />
    <dcmotor name="pid_hip_r_rx" joint="hip_r_rx" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="150 0 10 0 0 0" />
    <dcmotor name="pid_knee_r_ry" joint="knee_r_ry" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="60 0 4 0 0 0" />
    <dcmotor name="head_space_x" site="head_ctrl" refsite="head_space_ref" gear="0 0 0 1 0 0" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="8 0 1 0 0 0" />
    <dcmotor name="head_space_y" site="head_ctrl" refsite="head_space_ref" gear="0 0 0 0 1 0" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="8 0 1 0 0 0" />
    <dcmotor name="head_space_z" site="head_ctrl" refsite="head_space_ref" gear="0 0 0 0 0 1" input="pos" motorconst="1" resistance="1" inductance="0 0.05" controller="8 0 1 0 0 0" />
  </actuator>
  <sensor>
    <framelinacc name="pelvis-acc" objtype="site" objname="pelvis" />
    <framelinacc name="trunk-acc" objtype="site" objname="trunk" />
    <framelinacc name="head-acc" objtype="site" objname="head" />
    <framelinacc name="knee_l-acc" objtype="site" objname="knee_l" />
    <framelinacc name="knee_r-acc" objtype="site" objname="knee_r" />
    <frameangvel name="pelvis-angvel" objtype="site" objname="pelvis" />
    <frameangvel name="trunk-angvel" objtype="site" objname="trunk" />
    <frameangvel name="head-angvel" objtype="site" objname="head" />
    <frameangacc name="pelvis-angacc" objtype="site" objname="pelvis" />
    <frameangacc name="trunk-angacc" objtype="site" objname="trunk" />
    <frameangacc name="head-angacc" objtype="site" objname="head" />
    <framequat name="pelvis-quat" objtype="site" objname="pelvis" reftype="site" refname="seat_ref" />
    <framequat name="trunk-quat" objtype="site" objname="trunk" reftype="site" refname="seat_ref" />
    <framequat name="head-quat" objtype="site" objname="head" reftype="site" refname="seat_ref" />
    <framepos name="pelvis-pos" objtype="site" objname="pelvis" reftype="site" refname="seat_ref" />
    <framepos name="trunk-pos" objtype="site" objname="trunk" reftype="site" refname="seat_ref" />
    <framepos name="head-pos" objtype="site" objname="head" reftype="site" refname="seat_ref" />
    <framepos name="knee_l-pos" objtype="site" objname="knee_l" reftype="site" refname="seat_ref" />
    <framepos name="knee_r-pos" objtype="site" objname="knee_r" reftype="site" refname="seat_ref" />
    <framequat name="seat-quat" objtype="site" objname="seat_ref" />
    <framepos name="seat-pos" objtype="site" objname="seat_ref" />
    <contact name="pan-contact" subtree1="pelvis" subtree2="pan" data="force torque pos" reduce="netforce" />
    <contact name="backrest-contact" subtree1="pelvis" subtree2="backrest" data="force torque pos" reduce="netforce" />
    <contact name="floor-contact" subtree1="pelvis" subtree2="floor" data="force torque pos" reduce="netforce" />
    <actuatorfrc name="restraint_thigh_l_x-force" actuator="restraint_thigh_l_x" />
    <actuatorfrc name="restraint_thigh_l_y-force" actuator="restraint_thigh_l_y" />
    <actuatorfrc name="restraint_thigh_r_x-force" actuator="restraint_thigh_r_x" />
    <actuatorfrc name="restraint_thigh_r_y-force" actuator="restraint_thigh_r_y" />
    <actuatorfrc name="restraint_pelvis_x-force" actuator="restraint_pelvis_x" />
    <actuatorfrc name="restraint_pelvis_y-force" actuator="restraint_pelvis_y" />
    <actuatorfrc name="restraint_back_lumbar_back_y-force" actuator="restraint_back_lumbar_back_y" />
    <actuatorfrc name="restraint_back_lumbar_back_z-force" actuator="restraint_back_lumbar_back_z" />
    <actuatorfrc name="restraint_back_lumbar_back_torsion-force" actuator="restraint_back_lumbar_back_torsion" />
    <actuatorfrc name="restraint_back_midback_y-force" actuator="restraint_back_midback_y" />
    <actuatorfrc name="restraint_back_midback_z-force" actuator="restraint_back_midback_z" />
    <actuatorfrc name="restraint_back_midback_torsion-force" actuator="restraint_back_midback_torsion" />
  </sensor>
</mujoco>