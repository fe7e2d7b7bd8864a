<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CooperriderBogie"
  guid="{947ca72c-6286-44eb-a3fe-14497a672853}"
  description="Cooperrider bogie (frame + two wheelsets, 26 states) of a four-axle wagon on straight perfect track: Hertz normal forces, Kalker creep saturated by Shen-Hedrick-Elkins, RSGEO contact table, internal adaptive integrators (Dormand-Prince 5(4) by default, Tsitouras 5(4), Rosenbrock-W ROS34PW2); car-body ports at the secondary suspension"
  version="0.1.0"
  generationTool="cooperrider-bogie (hand-written modelDescription.xml)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="CooperriderBogie"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="1/m"><BaseUnit m="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="initialization, table loading, derailment and other events"/>
    <Category name="logStatusWarning" description="calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="calls that returned fmi2Discard (a wheel left the contact table)"/>
    <Category name="logStatusError" description="calls that returned fmi2Error (bad arguments, illegal call sequence, failed initialization)"/>
    <Category name="logAll" description="every call (off until fmi2SetDebugLogging asks for it, by name or for all categories)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="25" tolerance="1e-6" stepSize="0.01"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="V" valueReference="0" causality="input" variability="continuous" description="speed input V [m/s]; the actual speed adds the ramp">
      <Real unit="m/s" start="135"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="a" valueReference="1" causality="parameter" variability="fixed" description="half track gauge (nominal contact point lateral distance)">
      <Real unit="m" start="0.75"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="b" valueReference="2" causality="parameter" variability="fixed" description="half wheelbase">
      <Real unit="m" start="1.074"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="r0" valueReference="3" causality="parameter" variability="fixed" description="nominal rolling radius">
      <Real unit="m" start="0.425"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="d1" valueReference="4" causality="parameter" variability="fixed" description="lateral distance of primary springs k2, k3 from the centre of gravity">
      <Real unit="m" start="0.62"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="d2" valueReference="5" causality="parameter" variability="fixed" description="lateral distance of secondary vertical spring k5 and damper D1">
      <Real unit="m" start="0.68"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="h1" valueReference="6" causality="parameter" variability="fixed" description="vertical distance of primary lateral spring k1">
      <Real unit="m" start="0.0762"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="h2" valueReference="7" causality="parameter" variability="fixed" description="vertical distance of secondary lateral spring k4 and damper D2">
      <Real unit="m" start="0.6584"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="m_w" valueReference="8" causality="parameter" variability="fixed" description="wheelset mass">
      <Real unit="kg" start="1022"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="I_wx" valueReference="9" causality="parameter" variability="fixed" description="wheelset roll inertia">
      <Real unit="kg.m2" start="678"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="I_wy" valueReference="10" causality="parameter" variability="fixed" description="wheelset spin (pitch) inertia">
      <Real unit="kg.m2" start="80"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="I_wz" valueReference="11" causality="parameter" variability="fixed" description="wheelset yaw inertia">
      <Real unit="kg.m2" start="678"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="m_f" valueReference="12" causality="parameter" variability="fixed" description="frame mass">
      <Real unit="kg" start="2918.9"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="I_fx" valueReference="13" causality="parameter" variability="fixed" description="frame roll inertia">
      <Real unit="kg.m2" start="6780"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="I_fz" valueReference="14" causality="parameter" variability="fixed" description="frame yaw inertia">
      <Real unit="kg.m2" start="6780"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="m_c" valueReference="15" causality="parameter" variability="fixed" description="car body mass (static load only)">
      <Real unit="kg" start="44388"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="k1" valueReference="16" causality="parameter" variability="fixed" description="primary lateral spring, wheelset-frame">
      <Real unit="N/m" start="1823000"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="k2" valueReference="17" causality="parameter" variability="fixed" description="primary longitudinal spring">
      <Real unit="N/m" start="3646000"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="k3" valueReference="18" causality="parameter" variability="fixed" description="primary vertical spring">
      <Real unit="N/m" start="3646000"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="k4" valueReference="19" causality="parameter" variability="fixed" description="secondary lateral spring, frame-car body">
      <Real unit="N/m" start="182300"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="k5" valueReference="20" causality="parameter" variability="fixed" description="secondary vertical spring">
      <Real unit="N/m" start="333300"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="k6" valueReference="21" causality="parameter" variability="fixed" description="secondary torsion (yaw) spring">
      <Real unit="N.m/rad" start="2710000"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="D1" valueReference="22" causality="parameter" variability="fixed" description="secondary vertical damper">
      <Real unit="N.s/m" start="20000"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="D2" valueReference="23" causality="parameter" variability="fixed" description="secondary lateral damper">
      <Real unit="N.s/m" start="29200"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="D3" valueReference="24" causality="parameter" variability="fixed" description="frame yaw damper">
      <Real unit="N.m.s/rad" start="500000"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="Dm" valueReference="25" causality="parameter" variability="fixed" description="wheel/rail material damping in the normal direction">
      <Real unit="N.s/m" start="150000"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="E" valueReference="26" causality="parameter" variability="fixed" description="Young's modulus (steel)">
      <Real unit="Pa" start="210000000000"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="nu" valueReference="27" causality="parameter" variability="fixed" description="Poisson's ratio">
      <Real start="0.27"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="mu" valueReference="28" causality="parameter" variability="tunable" description="wheel/rail friction coefficient">
      <Real start="0.15"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="g" valueReference="29" causality="parameter" variability="fixed" description="gravity">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="front.y_start" valueReference="30" causality="parameter" variability="fixed" description="initial lateral displacement of the front wheelset (disturbance)">
      <Real unit="m" start="0.001"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="front.psi_start" valueReference="31" causality="parameter" variability="fixed" description="initial yaw angle of the front wheelset (disturbance)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="front.phi_start" valueReference="32" causality="parameter" variability="fixed" description="initial roll angle of the front wheelset (disturbance)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="rear.y_start" valueReference="33" causality="parameter" variability="fixed" description="initial lateral displacement of the rear wheelset (disturbance)">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="rear.psi_start" valueReference="34" causality="parameter" variability="fixed" description="initial yaw angle of the rear wheelset (disturbance)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="rear.phi_start" valueReference="35" causality="parameter" variability="fixed" description="initial roll angle of the rear wheelset (disturbance)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="frame.y_start" valueReference="36" causality="parameter" variability="fixed" description="initial lateral displacement of the frame frame (disturbance)">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="frame.psi_start" valueReference="37" causality="parameter" variability="fixed" description="initial yaw angle of the frame frame (disturbance)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="frame.phi_start" valueReference="38" causality="parameter" variability="fixed" description="initial roll angle of the frame frame (disturbance)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="ramp_acceleration" valueReference="39" causality="parameter" variability="fixed" description="speed ramp: V(t) = V + ramp_acceleration*max(0, t - ramp_start_time)">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="ramp_start_time" valueReference="40" causality="parameter" variability="fixed" description="start time of the speed ramp">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="rel_tol" valueReference="41" causality="parameter" variability="fixed" description="relative tolerance of the internal integrator (error norm of ode45); fmi2SetupExperiment's tolerance, when defined, sets it and abs_tol, and a value set afterwards wins">
      <Real start="1e-06"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="abs_tol" valueReference="42" causality="parameter" variability="fixed" description="absolute tolerance of the internal integrator; fmi2SetupExperiment's tolerance, when defined, sets it and rel_tol, and a value set afterwards wins">
      <Real start="1e-06"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="max_step" valueReference="43" causality="parameter" variability="fixed" description="largest internal integrator step; 0 means no limit">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="V_actual" valueReference="100" causality="output" variability="continuous" description="actual speed V(t) = V + ramp">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="front.y" valueReference="101" causality="output" variability="continuous" description="front: lateral displacement">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="front.y_dot" valueReference="102" causality="output" variability="continuous" description="front: lateral displacement velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="front.z" valueReference="103" causality="output" variability="continuous" description="front: vertical displacement">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="front.z_dot" valueReference="104" causality="output" variability="continuous" description="front: vertical displacement velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="front.psi" valueReference="105" causality="output" variability="continuous" description="front: yaw angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="front.psi_dot" valueReference="106" causality="output" variability="continuous" description="front: yaw angle velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="front.phi" valueReference="107" causality="output" variability="continuous" description="front: roll angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="front.phi_dot" valueReference="108" causality="output" variability="continuous" description="front: roll angle velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="rear.y" valueReference="109" causality="output" variability="continuous" description="rear: lateral displacement">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="rear.y_dot" valueReference="110" causality="output" variability="continuous" description="rear: lateral displacement velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="rear.z" valueReference="111" causality="output" variability="continuous" description="rear: vertical displacement">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="rear.z_dot" valueReference="112" causality="output" variability="continuous" description="rear: vertical displacement velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="rear.psi" valueReference="113" causality="output" variability="continuous" description="rear: yaw angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="rear.psi_dot" valueReference="114" causality="output" variability="continuous" description="rear: yaw angle velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="rear.phi" valueReference="115" causality="output" variability="continuous" description="rear: roll angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="rear.phi_dot" valueReference="116" causality="output" variability="continuous" description="rear: roll angle velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="frame.y" valueReference="117" causality="output" variability="continuous" description="frame: lateral displacement">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="frame.y_dot" valueReference="118" causality="output" variability="continuous" description="frame: lateral displacement velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="frame.z" valueReference="119" causality="output" variability="continuous" description="frame: vertical displacement">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="frame.z_dot" valueReference="120" causality="output" variability="continuous" description="frame: vertical displacement velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="frame.psi" valueReference="121" causality="output" variability="continuous" description="frame: yaw angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="frame.psi_dot" valueReference="122" causality="output" variability="continuous" description="frame: yaw angle velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="frame.phi" valueReference="123" causality="output" variability="continuous" description="frame: roll angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="frame.phi_dot" valueReference="124" causality="output" variability="continuous" description="frame: roll angle velocity">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="front.beta_dot" valueReference="125" causality="output" variability="continuous" description="front: spin perturbation">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="rear.beta_dot" valueReference="126" causality="output" variability="continuous" description="rear: spin perturbation">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="front.left.N_x" valueReference="127" causality="output" variability="continuous" description="front wheelset, left wheel: normal force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 73 -->
    <ScalarVariable name="front.left.N_y" valueReference="128" causality="output" variability="continuous" description="front wheelset, left wheel: normal force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 74 -->
    <ScalarVariable name="front.left.N_z" valueReference="129" causality="output" variability="continuous" description="front wheelset, left wheel: normal force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 75 -->
    <ScalarVariable name="front.left.F_x" valueReference="130" causality="output" variability="continuous" description="front wheelset, left wheel: creep force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 76 -->
    <ScalarVariable name="front.left.F_y" valueReference="131" causality="output" variability="continuous" description="front wheelset, left wheel: creep force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 77 -->
    <ScalarVariable name="front.left.F_z" valueReference="132" causality="output" variability="continuous" description="front wheelset, left wheel: creep force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 78 -->
    <ScalarVariable name="front.left.qpen" valueReference="133" causality="output" variability="continuous" description="front wheelset, left wheel: penetration (Hertz approach)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 79 -->
    <ScalarVariable name="front.left.xi_x" valueReference="134" causality="output" variability="continuous" description="front wheelset, left wheel: longitudinal creepage">
      <Real/>
    </ScalarVariable>
    <!-- 80 -->
    <ScalarVariable name="front.left.xi_y" valueReference="135" causality="output" variability="continuous" description="front wheelset, left wheel: lateral creepage">
      <Real/>
    </ScalarVariable>
    <!-- 81 -->
    <ScalarVariable name="front.left.xi_sp" valueReference="136" causality="output" variability="continuous" description="front wheelset, left wheel: spin creepage">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 82 -->
    <ScalarVariable name="front.left.delta" valueReference="137" causality="output" variability="continuous" description="front wheelset, left wheel: contact angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 83 -->
    <ScalarVariable name="front.left.r" valueReference="138" causality="output" variability="continuous" description="front wheelset, left wheel: rolling radius">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 84 -->
    <ScalarVariable name="front.left.Y" valueReference="139" causality="output" variability="continuous" description="front wheelset, left wheel: lateral wheel/rail force N_y + F_y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 85 -->
    <ScalarVariable name="front.left.Q" valueReference="140" causality="output" variability="continuous" description="front wheelset, left wheel: vertical wheel/rail force N_z + F_z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 86 -->
    <ScalarVariable name="front.left.Y_over_Q" valueReference="141" causality="output" variability="continuous" description="front wheelset, left wheel: derailment quotient Y/Q (0 without load)">
      <Real/>
    </ScalarVariable>
    <!-- 87 -->
    <ScalarVariable name="front.right.N_x" valueReference="142" causality="output" variability="continuous" description="front wheelset, right wheel: normal force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 88 -->
    <ScalarVariable name="front.right.N_y" valueReference="143" causality="output" variability="continuous" description="front wheelset, right wheel: normal force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 89 -->
    <ScalarVariable name="front.right.N_z" valueReference="144" causality="output" variability="continuous" description="front wheelset, right wheel: normal force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 90 -->
    <ScalarVariable name="front.right.F_x" valueReference="145" causality="output" variability="continuous" description="front wheelset, right wheel: creep force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 91 -->
    <ScalarVariable name="front.right.F_y" valueReference="146" causality="output" variability="continuous" description="front wheelset, right wheel: creep force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 92 -->
    <ScalarVariable name="front.right.F_z" valueReference="147" causality="output" variability="continuous" description="front wheelset, right wheel: creep force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 93 -->
    <ScalarVariable name="front.right.qpen" valueReference="148" causality="output" variability="continuous" description="front wheelset, right wheel: penetration (Hertz approach)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 94 -->
    <ScalarVariable name="front.right.xi_x" valueReference="149" causality="output" variability="continuous" description="front wheelset, right wheel: longitudinal creepage">
      <Real/>
    </ScalarVariable>
    <!-- 95 -->
    <ScalarVariable name="front.right.xi_y" valueReference="150" causality="output" variability="continuous" description="front wheelset, right wheel: lateral creepage">
      <Real/>
    </ScalarVariable>
    <!-- 96 -->
    <ScalarVariable name="front.right.xi_sp" valueReference="151" causality="output" variability="continuous" description="front wheelset, right wheel: spin creepage">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 97 -->
    <ScalarVariable name="front.right.delta" valueReference="152" causality="output" variability="continuous" description="front wheelset, right wheel: contact angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 98 -->
    <ScalarVariable name="front.right.r" valueReference="153" causality="output" variability="continuous" description="front wheelset, right wheel: rolling radius">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 99 -->
    <ScalarVariable name="front.right.Y" valueReference="154" causality="output" variability="continuous" description="front wheelset, right wheel: lateral wheel/rail force N_y + F_y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 100 -->
    <ScalarVariable name="front.right.Q" valueReference="155" causality="output" variability="continuous" description="front wheelset, right wheel: vertical wheel/rail force N_z + F_z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 101 -->
    <ScalarVariable name="front.right.Y_over_Q" valueReference="156" causality="output" variability="continuous" description="front wheelset, right wheel: derailment quotient Y/Q (0 without load)">
      <Real/>
    </ScalarVariable>
    <!-- 102 -->
    <ScalarVariable name="rear.left.N_x" valueReference="157" causality="output" variability="continuous" description="rear wheelset, left wheel: normal force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 103 -->
    <ScalarVariable name="rear.left.N_y" valueReference="158" causality="output" variability="continuous" description="rear wheelset, left wheel: normal force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 104 -->
    <ScalarVariable name="rear.left.N_z" valueReference="159" causality="output" variability="continuous" description="rear wheelset, left wheel: normal force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 105 -->
    <ScalarVariable name="rear.left.F_x" valueReference="160" causality="output" variability="continuous" description="rear wheelset, left wheel: creep force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 106 -->
    <ScalarVariable name="rear.left.F_y" valueReference="161" causality="output" variability="continuous" description="rear wheelset, left wheel: creep force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 107 -->
    <ScalarVariable name="rear.left.F_z" valueReference="162" causality="output" variability="continuous" description="rear wheelset, left wheel: creep force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 108 -->
    <ScalarVariable name="rear.left.qpen" valueReference="163" causality="output" variability="continuous" description="rear wheelset, left wheel: penetration (Hertz approach)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 109 -->
    <ScalarVariable name="rear.left.xi_x" valueReference="164" causality="output" variability="continuous" description="rear wheelset, left wheel: longitudinal creepage">
      <Real/>
    </ScalarVariable>
    <!-- 110 -->
    <ScalarVariable name="rear.left.xi_y" valueReference="165" causality="output" variability="continuous" description="rear wheelset, left wheel: lateral creepage">
      <Real/>
    </ScalarVariable>
    <!-- 111 -->
    <ScalarVariable name="rear.left.xi_sp" valueReference="166" causality="output" variability="continuous" description="rear wheelset, left wheel: spin creepage">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 112 -->
    <ScalarVariable name="rear.left.delta" valueReference="167" causality="output" variability="continuous" description="rear wheelset, left wheel: contact angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 113 -->
    <ScalarVariable name="rear.left.r" valueReference="168" causality="output" variability="continuous" description="rear wheelset, left wheel: rolling radius">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 114 -->
    <ScalarVariable name="rear.left.Y" valueReference="169" causality="output" variability="continuous" description="rear wheelset, left wheel: lateral wheel/rail force N_y + F_y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 115 -->
    <ScalarVariable name="rear.left.Q" valueReference="170" causality="output" variability="continuous" description="rear wheelset, left wheel: vertical wheel/rail force N_z + F_z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 116 -->
    <ScalarVariable name="rear.left.Y_over_Q" valueReference="171" causality="output" variability="continuous" description="rear wheelset, left wheel: derailment quotient Y/Q (0 without load)">
      <Real/>
    </ScalarVariable>
    <!-- 117 -->
    <ScalarVariable name="rear.right.N_x" valueReference="172" causality="output" variability="continuous" description="rear wheelset, right wheel: normal force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 118 -->
    <ScalarVariable name="rear.right.N_y" valueReference="173" causality="output" variability="continuous" description="rear wheelset, right wheel: normal force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 119 -->
    <ScalarVariable name="rear.right.N_z" valueReference="174" causality="output" variability="continuous" description="rear wheelset, right wheel: normal force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 120 -->
    <ScalarVariable name="rear.right.F_x" valueReference="175" causality="output" variability="continuous" description="rear wheelset, right wheel: creep force, track x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 121 -->
    <ScalarVariable name="rear.right.F_y" valueReference="176" causality="output" variability="continuous" description="rear wheelset, right wheel: creep force, track y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 122 -->
    <ScalarVariable name="rear.right.F_z" valueReference="177" causality="output" variability="continuous" description="rear wheelset, right wheel: creep force, track z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 123 -->
    <ScalarVariable name="rear.right.qpen" valueReference="178" causality="output" variability="continuous" description="rear wheelset, right wheel: penetration (Hertz approach)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 124 -->
    <ScalarVariable name="rear.right.xi_x" valueReference="179" causality="output" variability="continuous" description="rear wheelset, right wheel: longitudinal creepage">
      <Real/>
    </ScalarVariable>
    <!-- 125 -->
    <ScalarVariable name="rear.right.xi_y" valueReference="180" causality="output" variability="continuous" description="rear wheelset, right wheel: lateral creepage">
      <Real/>
    </ScalarVariable>
    <!-- 126 -->
    <ScalarVariable name="rear.right.xi_sp" valueReference="181" causality="output" variability="continuous" description="rear wheelset, right wheel: spin creepage">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 127 -->
    <ScalarVariable name="rear.right.delta" valueReference="182" causality="output" variability="continuous" description="rear wheelset, right wheel: contact angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 128 -->
    <ScalarVariable name="rear.right.r" valueReference="183" causality="output" variability="continuous" description="rear wheelset, right wheel: rolling radius">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 129 -->
    <ScalarVariable name="rear.right.Y" valueReference="184" causality="output" variability="continuous" description="rear wheelset, right wheel: lateral wheel/rail force N_y + F_y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 130 -->
    <ScalarVariable name="rear.right.Q" valueReference="185" causality="output" variability="continuous" description="rear wheelset, right wheel: vertical wheel/rail force N_z + F_z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 131 -->
    <ScalarVariable name="rear.right.Y_over_Q" valueReference="186" causality="output" variability="continuous" description="rear wheelset, right wheel: derailment quotient Y/Q (0 without load)">
      <Real/>
    </ScalarVariable>
    <!-- 132 -->
    <ScalarVariable name="front.sum_Y" valueReference="187" causality="output" variability="continuous" description="total lateral wheel/rail force of the front wheelset">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 133 -->
    <ScalarVariable name="rear.sum_Y" valueReference="188" causality="output" variability="continuous" description="total lateral wheel/rail force of the rear wheelset">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 134 -->
    <ScalarVariable name="accepted_steps" valueReference="247" causality="output" variability="discrete" description="accepted steps of the internal integrator">
      <Integer/>
    </ScalarVariable>
    <!-- 135 -->
    <ScalarVariable name="rejected_steps" valueReference="248" causality="output" variability="discrete" description="rejected steps of the internal integrator">
      <Integer/>
    </ScalarVariable>
    <!-- 136 -->
    <ScalarVariable name="rhs_evaluations" valueReference="249" causality="output" variability="discrete" description="right-hand-side evaluations of the internal integrator">
      <Integer/>
    </ScalarVariable>
    <!-- 137 -->
    <ScalarVariable name="contact_forces" valueReference="250" causality="parameter" variability="fixed" description="wheel/rail contact forces on">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 138 -->
    <ScalarVariable name="fix_front" valueReference="251" causality="parameter" variability="fixed" description="hold the front wheelset fixed at its initial state">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 139 -->
    <ScalarVariable name="fix_rear" valueReference="252" causality="parameter" variability="fixed" description="hold the rear wheelset fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 140 -->
    <ScalarVariable name="fix_frame" valueReference="253" causality="parameter" variability="fixed" description="hold the frame fixed">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- 141 -->
    <ScalarVariable name="contact_table" valueReference="254" causality="parameter" variability="fixed" description="path of an RSGEO contact table; empty: the table in the FMU's resources/">
      <String start=""/>
    </ScalarVariable>
    <!-- 142 -->
    <ScalarVariable name="max_internal_steps" valueReference="255" causality="parameter" variability="tunable" description="budget of internal integrator steps for one fmi2DoStep; beyond it the step ends with fmi2Discard at the last accepted time">
      <Integer min="1" start="500000"/>
    </ScalarVariable>
    <!-- 143 -->
    <ScalarVariable name="initial_state" valueReference="256" causality="parameter" variability="fixed" description="initial state rule: 'spec' (wheelsets at the centred static height z0, all else zero, plus the disturbances; the published runs), 'quasi-static' (heights and rolls of wheelsets and frame in quasi-static equilibrium at the disturbed lateral positions and yaws) or 'curving' (every position and spin in equilibrium with the track at the start, the steady curving state in a curve, plus the disturbances)">
      <String start="spec"/>
    </ScalarVariable>
    <!-- 144 -->
    <ScalarVariable name="integration_method" valueReference="257" causality="parameter" variability="fixed" description="the internal integrator: 'dopri5' (Dormand-Prince 5(4), ode45, the published results; the default), 'tsit5' (Tsitouras 5(4)) or 'ros34pw2' (the Rosenbrock-W method ROS34PW2 of order 3 with a reused finite-difference Jacobian); rel_tol and abs_tol apply to each">
      <String start="dopri5"/>
    </ScalarVariable>
    <!-- 145 -->
    <ScalarVariable name="car_body.y" valueReference="189" causality="input" variability="continuous" description="the car body's lateral displacement at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 146 -->
    <ScalarVariable name="car_body.y_dot" valueReference="190" causality="input" variability="continuous" description="the car body's lateral velocity at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 147 -->
    <ScalarVariable name="car_body.z" valueReference="191" causality="input" variability="continuous" description="the car body's vertical displacement at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 148 -->
    <ScalarVariable name="car_body.z_dot" valueReference="192" causality="input" variability="continuous" description="the car body's vertical velocity at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 149 -->
    <ScalarVariable name="car_body.psi" valueReference="193" causality="input" variability="continuous" description="the car body's yaw angle at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 150 -->
    <ScalarVariable name="car_body.psi_dot" valueReference="194" causality="input" variability="continuous" description="the car body's yaw rate at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- 151 -->
    <ScalarVariable name="car_body.phi" valueReference="195" causality="input" variability="continuous" description="the car body's roll angle at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 152 -->
    <ScalarVariable name="car_body.phi_dot" valueReference="196" causality="input" variability="continuous" description="the car body's roll rate at this bogie's secondary suspension (the point above the frame's centre at the height of the secondary lateral springs; docs/vehicle.md); 0: the spec's car body fixed in space">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- 153 -->
    <ScalarVariable name="car_body.F_y" valueReference="197" causality="output" variability="continuous" description="lateral force the secondary suspension exerts on the car body at the reference point (perturbation about static equilibrium; docs/vehicle.md)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 154 -->
    <ScalarVariable name="car_body.F_z" valueReference="198" causality="output" variability="continuous" description="vertical force the secondary suspension exerts on the car body at the reference point (perturbation about static equilibrium; docs/vehicle.md)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 155 -->
    <ScalarVariable name="car_body.M_z" valueReference="199" causality="output" variability="continuous" description="yaw moment the secondary suspension exerts on the car body at the reference point (perturbation about static equilibrium; docs/vehicle.md)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 156 -->
    <ScalarVariable name="car_body.M_x" valueReference="200" causality="output" variability="continuous" description="roll moment the secondary suspension exerts on the car body at the reference point (perturbation about static equilibrium; docs/vehicle.md)">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- 157 -->
    <ScalarVariable name="track" valueReference="258" causality="parameter" variability="fixed" description="path of a track file (JSON: straights, transitions, curves with cant; docs/track.md), absolute or relative to the working directory; empty: no track file">
      <String start=""/>
    </ScalarVariable>
    <!-- 158 -->
    <ScalarVariable name="curve_radius" valueReference="201" causality="parameter" variability="fixed" description="the common case of a track: a curve of this radius that goes on, after straight and transition; positive turns left (+y), negative right; 0: none, the straight track of the spec">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 159 -->
    <ScalarVariable name="cant" valueReference="202" causality="parameter" variability="fixed" description="the curve's cant, positive raising the outer rail whichever way it turns (110 mm over the 1.5 m between the rails: 0.0733)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 160 -->
    <ScalarVariable name="transition" valueReference="203" causality="parameter" variability="fixed" description="a transition (clothoid with a linear cant ramp) of this length before the curve, after the straight; at least the wheelbase 2b; 0: none">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 161 -->
    <ScalarVariable name="straight" valueReference="204" causality="parameter" variability="fixed" description="a straight of this length before the transition or the curve; 0: none">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 162 -->
    <ScalarVariable name="track_start" valueReference="205" causality="parameter" variability="fixed" description="the frame's distance along the track at the start time">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 163 -->
    <ScalarVariable name="front.s" valueReference="206" causality="output" variability="continuous" description="front wheelset: distance along the track (0 without a track)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 164 -->
    <ScalarVariable name="front.kappa" valueReference="207" causality="output" variability="continuous" description="front wheelset: the track's curvature there, positive turning left (0 without a track)">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 165 -->
    <ScalarVariable name="front.cant" valueReference="208" causality="output" variability="continuous" description="front wheelset: the track's cant there (0 without a track)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 166 -->
    <ScalarVariable name="rear.s" valueReference="209" causality="output" variability="continuous" description="rear wheelset: distance along the track (0 without a track)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 167 -->
    <ScalarVariable name="rear.kappa" valueReference="210" causality="output" variability="continuous" description="rear wheelset: the track's curvature there, positive turning left (0 without a track)">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 168 -->
    <ScalarVariable name="rear.cant" valueReference="211" causality="output" variability="continuous" description="rear wheelset: the track's cant there (0 without a track)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 169 -->
    <ScalarVariable name="frame.s" valueReference="212" causality="output" variability="continuous" description="bogie frame: distance along the track (0 without a track)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 170 -->
    <ScalarVariable name="frame.kappa" valueReference="213" causality="output" variability="continuous" description="bogie frame: the track's curvature there, positive turning left (0 without a track)">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 171 -->
    <ScalarVariable name="frame.cant" valueReference="214" causality="output" variability="continuous" description="bogie frame: the track's cant there (0 without a track)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 172 -->
    <ScalarVariable name="front.rail.lateral" valueReference="215" causality="input" variability="continuous" description="front wheelset: the rails' lateral offset from the design track, +y to the left (alignment), linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 173 -->
    <ScalarVariable name="front.rail.vertical" valueReference="216" causality="input" variability="continuous" description="front wheelset: the rails' height over the design track, +z up (level), linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 174 -->
    <ScalarVariable name="front.rail.cross_level" valueReference="217" causality="input" variability="continuous" description="front wheelset: the left rail's height above the right one's (cross level), linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 175 -->
    <ScalarVariable name="front.rail.gauge" valueReference="218" causality="input" variability="continuous" description="front wheelset: the gauge's widening from the nominal, each rail moved out by half, linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 176 -->
    <ScalarVariable name="front.rail.lateral_rate" valueReference="219" causality="input" variability="continuous" description="front wheelset: the time rate of front.rail.lateral: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 177 -->
    <ScalarVariable name="front.rail.vertical_rate" valueReference="220" causality="input" variability="continuous" description="front wheelset: the time rate of front.rail.vertical: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 178 -->
    <ScalarVariable name="front.rail.cross_level_rate" valueReference="221" causality="input" variability="continuous" description="front wheelset: the time rate of front.rail.cross_level: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 179 -->
    <ScalarVariable name="front.rail.gauge_rate" valueReference="222" causality="input" variability="continuous" description="front wheelset: the time rate of front.rail.gauge: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 180 -->
    <ScalarVariable name="rear.rail.lateral" valueReference="223" causality="input" variability="continuous" description="rear wheelset: the rails' lateral offset from the design track, +y to the left (alignment), linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 181 -->
    <ScalarVariable name="rear.rail.vertical" valueReference="224" causality="input" variability="continuous" description="rear wheelset: the rails' height over the design track, +z up (level), linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 182 -->
    <ScalarVariable name="rear.rail.cross_level" valueReference="225" causality="input" variability="continuous" description="rear wheelset: the left rail's height above the right one's (cross level), linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 183 -->
    <ScalarVariable name="rear.rail.gauge" valueReference="226" causality="input" variability="continuous" description="rear wheelset: the gauge's widening from the nominal, each rail moved out by half, linear over the next step at its rate; docs/track.md, eq. (I1); 0: the design track">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 184 -->
    <ScalarVariable name="rear.rail.lateral_rate" valueReference="227" causality="input" variability="continuous" description="rear wheelset: the time rate of rear.rail.lateral: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 185 -->
    <ScalarVariable name="rear.rail.vertical_rate" valueReference="228" causality="input" variability="continuous" description="rear wheelset: the time rate of rear.rail.vertical: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 186 -->
    <ScalarVariable name="rear.rail.cross_level_rate" valueReference="229" causality="input" variability="continuous" description="rear wheelset: the time rate of rear.rail.cross_level: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 187 -->
    <ScalarVariable name="rear.rail.gauge_rate" valueReference="230" causality="input" variability="continuous" description="rear wheelset: the time rate of rear.rail.gauge: the rails' velocity in the contact, and the value's slope over the next step">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 188 -->
    <ScalarVariable name="front.left.Y_over_Q_2m" valueReference="231" causality="output" variability="continuous" description="front wheelset, left wheel: the 2 m sliding mean of Y/Q through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps (docs/track.md, Running-safety figures); over the distance covered while less than 2 m, 0 before the first step">
      <Real/>
    </ScalarVariable>
    <!-- 189 -->
    <ScalarVariable name="front.right.Y_over_Q_2m" valueReference="232" causality="output" variability="continuous" description="front wheelset, right wheel: the 2 m sliding mean of Y/Q through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps (docs/track.md, Running-safety figures); over the distance covered while less than 2 m, 0 before the first step">
      <Real/>
    </ScalarVariable>
    <!-- 190 -->
    <ScalarVariable name="rear.left.Y_over_Q_2m" valueReference="233" causality="output" variability="continuous" description="rear wheelset, left wheel: the 2 m sliding mean of Y/Q through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps (docs/track.md, Running-safety figures); over the distance covered while less than 2 m, 0 before the first step">
      <Real/>
    </ScalarVariable>
    <!-- 191 -->
    <ScalarVariable name="rear.right.Y_over_Q_2m" valueReference="234" causality="output" variability="continuous" description="rear wheelset, right wheel: the 2 m sliding mean of Y/Q through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps (docs/track.md, Running-safety figures); over the distance covered while less than 2 m, 0 before the first step">
      <Real/>
    </ScalarVariable>
    <!-- 192 -->
    <ScalarVariable name="front.sum_Y_2m" valueReference="235" causality="output" variability="continuous" description="front wheelset: the 2 m sliding mean of the track-shifting force Σ Y through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps (docs/track.md, Running-safety figures; Prud'homme's limit 54.4 kN); over the distance covered while less than 2 m, 0 before the first step">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 193 -->
    <ScalarVariable name="rear.sum_Y_2m" valueReference="236" causality="output" variability="continuous" description="rear wheelset: the 2 m sliding mean of the track-shifting force Σ Y through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps (docs/track.md, Running-safety figures; Prud'homme's limit 54.4 kN); over the distance covered while less than 2 m, 0 before the first step">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 194 -->
    <ScalarVariable name="dampers" valueReference="259" causality="parameter" variability="fixed" description="path of a dampers file (JSON: force-velocity curves, a table or a blow-off law, in place of the linear D1, D2, D3; docs/vehicle.md, Nonlinear dampers), absolute or relative to the working directory; empty: the spec's linear dampers">
      <String start=""/>
    </ScalarVariable>
    <!-- 195 -->
    <ScalarVariable name="front.sum_Y_rms_100m" valueReference="237" causality="output" variability="continuous" description="front wheelset: the current rms over 100 m of the track-shifting force Σ Y (about the window's mean), through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps: the standard's stability criterion, against half of Prud'homme's limit (27.2 kN for the spec's bogie; docs/track.md, Running-safety figures); over the distance covered while less than 100 m, 0 before the first step">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 196 -->
    <ScalarVariable name="rear.sum_Y_rms_100m" valueReference="238" causality="output" variability="continuous" description="rear wheelset: the current rms over 100 m of the track-shifting force Σ Y (about the window's mean), through EN 14363's 20 Hz low-pass filter, sampled every 1 ms of absolute time within the steps: the standard's stability criterion, against half of Prud'homme's limit (27.2 kN for the spec's bogie; docs/track.md, Running-safety figures); over the distance covered while less than 100 m, 0 before the first step">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 197 -->
    <ScalarVariable name="car_body_share" valueReference="260" causality="parameter" variability="fixed" description="on a track: the frame carries the car body's quasi-static lateral load (m_c/2)(V^2 kappa - g phi_t), as for the spec's car body held in the track-following frame; false when the car_body.* inputs come from CarBody.fmu on the same track, which has the car body's own equations (docs/track.md, eq. (T8)); on the spec's straight it changes nothing">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 198 -->
    <ScalarVariable name="front.left.Y_over_Q_2m_peak" valueReference="239" causality="output" variability="continuous" description="front wheelset, left wheel: the largest |Y/Q| of its 2 m sliding means (front.left.Y_over_Q_2m) over full windows since the start, every 1 ms sample counted: the figure EN 14363 limits (0.8); 0 until the run has covered 2 m">
      <Real/>
    </ScalarVariable>
    <!-- 199 -->
    <ScalarVariable name="front.right.Y_over_Q_2m_peak" valueReference="240" causality="output" variability="continuous" description="front wheelset, right wheel: the largest |Y/Q| of its 2 m sliding means over full windows since the start, every 1 ms sample counted; 0 until the run has covered 2 m">
      <Real/>
    </ScalarVariable>
    <!-- 200 -->
    <ScalarVariable name="rear.left.Y_over_Q_2m_peak" valueReference="241" causality="output" variability="continuous" description="rear wheelset, left wheel: the largest |Y/Q| of its 2 m sliding means over full windows since the start, every 1 ms sample counted; 0 until the run has covered 2 m">
      <Real/>
    </ScalarVariable>
    <!-- 201 -->
    <ScalarVariable name="rear.right.Y_over_Q_2m_peak" valueReference="242" causality="output" variability="continuous" description="rear wheelset, right wheel: the largest |Y/Q| of its 2 m sliding means over full windows since the start, every 1 ms sample counted; 0 until the run has covered 2 m">
      <Real/>
    </ScalarVariable>
    <!-- 202 -->
    <ScalarVariable name="front.sum_Y_2m_peak" valueReference="243" causality="output" variability="continuous" description="front wheelset: the largest |Σ Y| of its 2 m sliding means over full windows since the start, every 1 ms sample counted: against Prud'homme's limit; 0 until the run has covered 2 m">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 203 -->
    <ScalarVariable name="rear.sum_Y_2m_peak" valueReference="244" causality="output" variability="continuous" description="rear wheelset: the largest |Σ Y| of its 2 m sliding means over full windows since the start, every 1 ms sample counted: against Prud'homme's limit; 0 until the run has covered 2 m">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 204 -->
    <ScalarVariable name="front.sum_Y_rms_100m_peak" valueReference="245" causality="output" variability="continuous" description="front wheelset: the largest 100 m rms of Σ Y over full windows since the start, every 1 ms sample counted: the stability criterion, against half of Prud'homme's limit; 0 until the run has covered 100 m">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 205 -->
    <ScalarVariable name="rear.sum_Y_rms_100m_peak" valueReference="246" causality="output" variability="continuous" description="rear wheelset: the largest 100 m rms of Σ Y over full windows since the start, every 1 ms sample counted: the stability criterion, against half of Prud'homme's limit; 0 until the run has covered 100 m">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 206 -->
    <ScalarVariable name="time" valueReference="261" causality="independent" variability="continuous" description="simulation time">
      <Real unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <!-- Outputs: none depends on an input within zero time. Each is the state at the
       communication point; an input set there applies over the next step.
       InitialUnknowns: the start's velocities, the step counters and the running-safety
       means depend on no known (every velocity starts at 0, the means at 0 before the
       first step); every other output on the inputs and parameters,
       through the static equilibrium, so it lists none (all knowns).
       tests/python/test_model_structure.py measures both against the FMU. -->
  <ModelStructure>
    <Outputs>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="97" dependencies=""/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies=""/>
      <Unknown index="100" dependencies=""/>
      <Unknown index="101" dependencies=""/>
      <Unknown index="102" dependencies=""/>
      <Unknown index="103" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="105" dependencies=""/>
      <Unknown index="106" dependencies=""/>
      <Unknown index="107" dependencies=""/>
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
      <Unknown index="110" dependencies=""/>
      <Unknown index="111" dependencies=""/>
      <Unknown index="112" dependencies=""/>
      <Unknown index="113" dependencies=""/>
      <Unknown index="114" dependencies=""/>
      <Unknown index="115" dependencies=""/>
      <Unknown index="116" dependencies=""/>
      <Unknown index="117" dependencies=""/>
      <Unknown index="118" dependencies=""/>
      <Unknown index="119" dependencies=""/>
      <Unknown index="120" dependencies=""/>
      <Unknown index="121" dependencies=""/>
      <Unknown index="122" dependencies=""/>
      <Unknown index="123" dependencies=""/>
      <Unknown index="124" dependencies=""/>
      <Unknown index="125" dependencies=""/>
      <Unknown index="126" dependencies=""/>
      <Unknown index="127" dependencies=""/>
      <Unknown index="128" dependencies=""/>
      <Unknown index="129" dependencies=""/>
      <Unknown index="130" dependencies=""/>
      <Unknown index="131" dependencies=""/>
      <Unknown index="132" dependencies=""/>
      <Unknown index="133" dependencies=""/>
      <Unknown index="134" dependencies=""/>
      <Unknown index="135" dependencies=""/>
      <Unknown index="136" dependencies=""/>
      <Unknown index="153" dependencies=""/>
      <Unknown index="154" dependencies=""/>
      <Unknown index="155" dependencies=""/>
      <Unknown index="156" dependencies=""/>
      <Unknown index="163" dependencies=""/>
      <Unknown index="164" dependencies=""/>
      <Unknown index="165" dependencies=""/>
      <Unknown index="166" dependencies=""/>
      <Unknown index="167" dependencies=""/>
      <Unknown index="168" dependencies=""/>
      <Unknown index="169" dependencies=""/>
      <Unknown index="170" dependencies=""/>
      <Unknown index="171" dependencies=""/>
      <Unknown index="188" dependencies=""/>
      <Unknown index="189" dependencies=""/>
      <Unknown index="190" dependencies=""/>
      <Unknown index="191" dependencies=""/>
      <Unknown index="192" dependencies=""/>
      <Unknown index="193" dependencies=""/>
      <Unknown index="195" dependencies=""/>
      <Unknown index="196" dependencies=""/>
      <Unknown index="198" dependencies=""/>
      <Unknown index="199" dependencies=""/>
      <Unknown index="200" dependencies=""/>
      <Unknown index="201" dependencies=""/>
      <Unknown index="202" dependencies=""/>
      <Unknown index="203" dependencies=""/>
      <Unknown index="204" dependencies=""/>
      <Unknown index="205" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48"/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50"/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52"/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54"/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56"/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58"/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60"/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62"/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64"/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66"/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68"/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134" dependencies=""/>
      <Unknown index="135" dependencies=""/>
      <Unknown index="136" dependencies=""/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="188" dependencies=""/>
      <Unknown index="189" dependencies=""/>
      <Unknown index="190" dependencies=""/>
      <Unknown index="191" dependencies=""/>
      <Unknown index="192" dependencies=""/>
      <Unknown index="193" dependencies=""/>
      <Unknown index="195" dependencies=""/>
      <Unknown index="196" dependencies=""/>
      <Unknown index="198" dependencies=""/>
      <Unknown index="199" dependencies=""/>
      <Unknown index="200" dependencies=""/>
      <Unknown index="201" dependencies=""/>
      <Unknown index="202" dependencies=""/>
      <Unknown index="203" dependencies=""/>
      <Unknown index="204" dependencies=""/>
      <Unknown index="205" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
