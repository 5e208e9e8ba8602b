<?xml version="1.0"?>
<!--
  The M300-class quadrotor at its maximum take-off mass: 9.0 kg (6.3 kg airframe and batteries,
  2.7 kg payload under the CG). Same rotors and motors as m300.xml; only mass and inertia differ.
  A second airframe is this: a second file, no code.

  The aircraft is data: the Python flight controller reads everything it needs (mass, inertia,
  rotor positions, spin directions, thrust limit, torque coefficient, motor time constant) from
  the properties this file defines. A second airframe is a second file like this one.

  Units: every number below carries a JSBSim unit attribute or is SI by its property name
  (*-N, *-m, *-s). The only imperial quantity is the force handed to JSBSim, converted in one
  place: the property rotor/lbf-per-N.

  Rotor layout (X configuration, PX4 numbering), body frame x forward, y right:
    rotor 1 front-right CCW, rotor 2 rear-left CCW, rotor 3 front-left CW, rotor 4 rear-right CW.
  Structural frame (JSBSim): x aft, y right, z up, origin at the CG.
-->
<fdm_config name="m300_mtow" version="2.0" release="BETA">
  <fileheader>
    <author>skyspec</author>
    <description>M300-class quadrotor at 9 kg MTOW for the skyspec SITL; thrust as external forces.</description>
  </fileheader>

  <metrics>
    <!-- Reference area = effective horizontal drag area CdA of the body and arms. -->
    <wingarea unit="M2">0.12</wingarea>
    <wingspan unit="M">0.895</wingspan>
    <chord unit="M">0.3</chord>
    <location name="AERORP" unit="M"><x>0</x><y>0</y><z>0</z></location>
    <location name="EYEPOINT" unit="M"><x>0</x><y>0</y><z>0</z></location>
    <location name="VRP" unit="M"><x>0</x><y>0</y><z>0</z></location>
  </metrics>

  <mass_balance>
    <!-- The m300 inertia plus a 2.7 kg gimbal payload 0.15 m below the CG (roll/pitch +0.06). -->
    <ixx unit="KG*M2">0.26</ixx>
    <iyy unit="KG*M2">0.28</iyy>
    <izz unit="KG*M2">0.38</izz>
    <ixy unit="KG*M2">0</ixy>
    <ixz unit="KG*M2">0</ixz>
    <iyz unit="KG*M2">0</iyz>
    <emptywt unit="KG">9.0</emptywt>
    <location name="CG" unit="M"><x>0</x><y>0</y><z>0</z></location>
  </mass_balance>

  <ground_reactions>
    <!-- Landing-gear feet 0.33 m below the CG. Soft enough to stay stable at the 100 Hz step
         (c dt / m < 1): 8 mm static deflection, damping ratio 0.9. -->
    <contact type="STRUCTURE" name="FOOT_FL">
      <location unit="M"><x>-0.18</x><y>-0.22</y><z>-0.33</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.6</dynamic_friction>
      <spring_coeff unit="N/M">2000</spring_coeff><damping_coeff unit="N/M/SEC">100</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="FOOT_FR">
      <location unit="M"><x>-0.18</x><y>0.22</y><z>-0.33</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.6</dynamic_friction>
      <spring_coeff unit="N/M">2000</spring_coeff><damping_coeff unit="N/M/SEC">100</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="FOOT_RL">
      <location unit="M"><x>0.18</x><y>-0.22</y><z>-0.33</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.6</dynamic_friction>
      <spring_coeff unit="N/M">2000</spring_coeff><damping_coeff unit="N/M/SEC">100</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="FOOT_RR">
      <location unit="M"><x>0.18</x><y>0.22</y><z>-0.33</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.6</dynamic_friction>
      <spring_coeff unit="N/M">2000</spring_coeff><damping_coeff unit="N/M/SEC">100</damping_coeff>
    </contact>
  </ground_reactions>

  <system name="rotors">
    <!-- Airframe constants the controller reads. -->
    <property value="4">rotor/count</property>
    <property value="34.0">rotor/thrust-max-N</property>       <!-- per rotor, static -->
    <property value="20">rotor/bandwidth-rad_s</property>      <!-- 1 / 0.05 s: ESC + motor + 21" prop -->
    <property value="0.018">rotor/torque-per-thrust-m</property>
    <property value="0.2248089431">rotor/lbf-per-N</property>
    <property value="0.7375621">rotor/lbfft-per-Nm</property>
    <!-- Spin: +1 CCW seen from above (reaction torque turns the body CW = +yaw in NED). -->
    <property value="1">rotor/spin[0]</property>
    <property value="1">rotor/spin[1]</property>
    <property value="-1">rotor/spin[2]</property>
    <property value="-1">rotor/spin[3]</property>
    <!-- Commands 0..1 written by the controller; efficiency < 1 injects a motor failure. -->
    <property value="0">fcs/throttle-cmd-norm[0]</property>
    <property value="0">fcs/throttle-cmd-norm[1]</property>
    <property value="0">fcs/throttle-cmd-norm[2]</property>
    <property value="0">fcs/throttle-cmd-norm[3]</property>
    <property value="1">fcs/rotor-efficiency[0]</property>
    <property value="1">fcs/rotor-efficiency[1]</property>
    <property value="1">fcs/rotor-efficiency[2]</property>
    <property value="1">fcs/rotor-efficiency[3]</property>

    <channel name="motors">
      <!-- First-order motor lag, then the thrust limit. -->
      <lag_filter name="rotor/lag[0]"><input>fcs/throttle-cmd-norm[0]</input><c1>rotor/bandwidth-rad_s</c1>
        <clipto><min>0</min><max>1</max></clipto></lag_filter>
      <lag_filter name="rotor/lag[1]"><input>fcs/throttle-cmd-norm[1]</input><c1>rotor/bandwidth-rad_s</c1>
        <clipto><min>0</min><max>1</max></clipto></lag_filter>
      <lag_filter name="rotor/lag[2]"><input>fcs/throttle-cmd-norm[2]</input><c1>rotor/bandwidth-rad_s</c1>
        <clipto><min>0</min><max>1</max></clipto></lag_filter>
      <lag_filter name="rotor/lag[3]"><input>fcs/throttle-cmd-norm[3]</input><c1>rotor/bandwidth-rad_s</c1>
        <clipto><min>0</min><max>1</max></clipto></lag_filter>
      <fcs_function name="rotor/thrust-N[0]"><function><product>
        <property>rotor/lag[0]</property><property>fcs/rotor-efficiency[0]</property><property>rotor/thrust-max-N</property>
      </product></function></fcs_function>
      <fcs_function name="rotor/thrust-N[1]"><function><product>
        <property>rotor/lag[1]</property><property>fcs/rotor-efficiency[1]</property><property>rotor/thrust-max-N</property>
      </product></function></fcs_function>
      <fcs_function name="rotor/thrust-N[2]"><function><product>
        <property>rotor/lag[2]</property><property>fcs/rotor-efficiency[2]</property><property>rotor/thrust-max-N</property>
      </product></function></fcs_function>
      <fcs_function name="rotor/thrust-N[3]"><function><product>
        <property>rotor/lag[3]</property><property>fcs/rotor-efficiency[3]</property><property>rotor/thrust-max-N</property>
      </product></function></fcs_function>
      <fcs_function name="rotor/yaw-moment-Nm"><function><product>
        <property>rotor/torque-per-thrust-m</property>
        <sum>
          <product><property>rotor/spin[0]</property><property>rotor/thrust-N[0]</property></product>
          <product><property>rotor/spin[1]</property><property>rotor/thrust-N[1]</property></product>
          <product><property>rotor/spin[2]</property><property>rotor/thrust-N[2]</property></product>
          <product><property>rotor/spin[3]</property><property>rotor/thrust-N[3]</property></product>
        </sum>
      </product></function></fcs_function>
    </channel>
  </system>

  <external_reactions>
    <!-- Thrust along body -z (up) at each hub; positions in the structural frame. -->
    <force name="rotor1" frame="BODY">
      <function><product><property>rotor/thrust-N[0]</property><property>rotor/lbf-per-N</property></product></function>
      <location unit="M"><x>-0.31637</x><y>0.31637</y><z>0.05</z></location>
      <direction><x>0</x><y>0</y><z>-1</z></direction>
    </force>
    <force name="rotor2" frame="BODY">
      <function><product><property>rotor/thrust-N[1]</property><property>rotor/lbf-per-N</property></product></function>
      <location unit="M"><x>0.31637</x><y>-0.31637</y><z>0.05</z></location>
      <direction><x>0</x><y>0</y><z>-1</z></direction>
    </force>
    <force name="rotor3" frame="BODY">
      <function><product><property>rotor/thrust-N[2]</property><property>rotor/lbf-per-N</property></product></function>
      <location unit="M"><x>-0.31637</x><y>-0.31637</y><z>0.05</z></location>
      <direction><x>0</x><y>0</y><z>-1</z></direction>
    </force>
    <force name="rotor4" frame="BODY">
      <function><product><property>rotor/thrust-N[3]</property><property>rotor/lbf-per-N</property></product></function>
      <location unit="M"><x>0.31637</x><y>0.31637</y><z>0.05</z></location>
      <direction><x>0</x><y>0</y><z>-1</z></direction>
    </force>
    <moment name="rotor-yaw" frame="BODY">
      <function><product><property>rotor/yaw-moment-Nm</property><property>rotor/lbfft-per-Nm</property></product></function>
      <direction><x>0</x><y>0</y><z>1</z></direction>
    </moment>
  </external_reactions>

  <aerodynamics>
    <!-- Quadratic body drag on the air-relative body velocity: 0.5 rho |v| v CdA.
         Horizontal CdA = the reference area; vertical CdA (props and arms) 2.5 x larger. -->
    <axis name="X">
      <function name="aero/force/drag-x">
        <product><value>-0.5</value><property>atmosphere/rho-slugs_ft3</property>
          <property>velocities/u-aero-fps</property><abs><property>velocities/u-aero-fps</property></abs>
          <property>metrics/Sw-sqft</property></product>
      </function>
    </axis>
    <axis name="Y">
      <function name="aero/force/drag-y">
        <product><value>-0.5</value><property>atmosphere/rho-slugs_ft3</property>
          <property>velocities/v-aero-fps</property><abs><property>velocities/v-aero-fps</property></abs>
          <property>metrics/Sw-sqft</property></product>
      </function>
    </axis>
    <axis name="Z">
      <function name="aero/force/drag-z">
        <product><value>-1.25</value><property>atmosphere/rho-slugs_ft3</property>
          <property>velocities/w-aero-fps</property><abs><property>velocities/w-aero-fps</property></abs>
          <property>metrics/Sw-sqft</property></product>
      </function>
    </axis>
    <!-- Rotational damping of the rotor disks and arms, 0.05 N m per rad/s on each axis. -->
    <axis name="ROLL">
      <function name="aero/moment/damping-roll">
        <product><value>-0.05</value><property>velocities/p-aero-rad_sec</property><property>rotor/lbfft-per-Nm</property></product>
      </function>
    </axis>
    <axis name="PITCH">
      <function name="aero/moment/damping-pitch">
        <product><value>-0.05</value><property>velocities/q-aero-rad_sec</property><property>rotor/lbfft-per-Nm</property></product>
      </function>
    </axis>
    <axis name="YAW">
      <function name="aero/moment/damping-yaw">
        <product><value>-0.05</value><property>velocities/r-aero-rad_sec</property><property>rotor/lbfft-per-Nm</property></product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
