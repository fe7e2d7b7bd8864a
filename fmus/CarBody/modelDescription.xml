<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CarBody"
  guid="{53405270-d19e-45f4-9170-997dd3977b7d}"
  description="Rigid car body of a four-axle wagon (lateral, vertical, yaw, roll, pitch; 10 states) carried by two Cooperrider bogies at +l and -l: inputs each bogie's secondary-suspension loads, outputs the motion at each bogie's reference point; each communication step integrated in closed form (docs/vehicle.md)"
  version="0.1.0"
  generationTool="cooperrider-bogie (hand-written modelDescription.xml)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="CarBody"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="1/m"><BaseUnit m="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="initialization and other events"/>
    <Category name="logStatusWarning" description="calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="calls that returned fmi2Discard (a step whose motion would not be finite)"/>
    <Category name="logStatusError" description="calls that returned fmi2Error (bad arguments, illegal call sequence)"/>
    <Category name="logAll" description="every call (off until fmi2SetDebugLogging asks for it, by name or for all categories)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="25" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="m_c" valueReference="0" causality="parameter" variability="fixed" description="mass of the car body">
      <Real unit="kg" start="44388"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="I_cx" valueReference="1" causality="parameter" variability="fixed" description="roll moment of inertia about the centre of mass">
      <Real unit="kg.m2" start="280000"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="I_cy" valueReference="2" causality="parameter" variability="fixed" description="pitch moment of inertia about the centre of mass">
      <Real unit="kg.m2" start="500000"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="I_cz" valueReference="3" causality="parameter" variability="fixed" description="yaw moment of inertia about the centre of mass">
      <Real unit="kg.m2" start="500000"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="l" valueReference="4" causality="parameter" variability="fixed" description="half the distance between the bogie centres: the bogies' reference points are at x = +l (leading) and x = -l (trailing)">
      <Real unit="m" start="7.5"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="h_c" valueReference="5" causality="parameter" variability="fixed" description="height of the centre of mass above the bogies' reference points (the secondary lateral springs): 1.5584 m above the frames' centres of mass less h2 = 0.6584 m">
      <Real unit="m" start="0.9"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="y_start" valueReference="6" causality="parameter" variability="fixed" description="lateral displacement of the centre of mass at the start time (a perturbation about static equilibrium); the velocities start at 0">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="z_start" valueReference="7" causality="parameter" variability="fixed" description="vertical displacement of the centre of mass at the start time (a perturbation about static equilibrium); the velocities start at 0">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="psi_start" valueReference="8" causality="parameter" variability="fixed" description="yaw angle of the centre of mass at the start time (a perturbation about static equilibrium); the velocities start at 0">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="phi_start" valueReference="9" causality="parameter" variability="fixed" description="roll angle of the centre of mass at the start time (a perturbation about static equilibrium); the velocities start at 0">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="theta_start" valueReference="10" causality="parameter" variability="fixed" description="pitch angle of the centre of mass at the start time (a perturbation about static equilibrium); the velocities start at 0">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="leading.F_y" valueReference="11" causality="input" variability="continuous" description="lateral force the leading bogie's secondary suspension exerts on the car body at its reference point (x = +l), perturbation about static equilibrium: wire the leading bogie FMU's car_body.F_y here">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="leading.F_z" valueReference="12" causality="input" variability="continuous" description="vertical force the leading bogie's secondary suspension exerts on the car body at its reference point (x = +l), perturbation about static equilibrium: wire the leading bogie FMU's car_body.F_z here">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="leading.M_z" valueReference="13" causality="input" variability="continuous" description="yaw moment the leading bogie's secondary suspension exerts on the car body at its reference point (x = +l), perturbation about static equilibrium: wire the leading bogie FMU's car_body.M_z here">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="leading.M_x" valueReference="14" causality="input" variability="continuous" description="roll moment the leading bogie's secondary suspension exerts on the car body at its reference point (x = +l), perturbation about static equilibrium: wire the leading bogie FMU's car_body.M_x here">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="trailing.F_y" valueReference="15" causality="input" variability="continuous" description="lateral force the trailing bogie's secondary suspension exerts on the car body at its reference point (x = -l), perturbation about static equilibrium: wire the trailing bogie FMU's car_body.F_y here">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="trailing.F_z" valueReference="16" causality="input" variability="continuous" description="vertical force the trailing bogie's secondary suspension exerts on the car body at its reference point (x = -l), perturbation about static equilibrium: wire the trailing bogie FMU's car_body.F_z here">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="trailing.M_z" valueReference="17" causality="input" variability="continuous" description="yaw moment the trailing bogie's secondary suspension exerts on the car body at its reference point (x = -l), perturbation about static equilibrium: wire the trailing bogie FMU's car_body.M_z here">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="trailing.M_x" valueReference="18" causality="input" variability="continuous" description="roll moment the trailing bogie's secondary suspension exerts on the car body at its reference point (x = -l), perturbation about static equilibrium: wire the trailing bogie FMU's car_body.M_x here">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="leading.y" valueReference="19" causality="output" variability="continuous" description="the car body's lateral displacement at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.y">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="leading.y_dot" valueReference="20" causality="output" variability="continuous" description="the car body's lateral velocity at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.y_dot">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="leading.z" valueReference="21" causality="output" variability="continuous" description="the car body's vertical displacement at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.z">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="leading.z_dot" valueReference="22" causality="output" variability="continuous" description="the car body's vertical velocity at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.z_dot">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="leading.psi" valueReference="23" causality="output" variability="continuous" description="the car body's yaw angle at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.psi">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="leading.psi_dot" valueReference="24" causality="output" variability="continuous" description="the car body's yaw rate at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.psi_dot">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="leading.phi" valueReference="25" causality="output" variability="continuous" description="the car body's roll angle at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.phi">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="leading.phi_dot" valueReference="26" causality="output" variability="continuous" description="the car body's roll rate at the leading bogie's reference point (x = +l, h_c below the centre of mass): wire it to the leading bogie FMU's car_body.phi_dot">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="trailing.y" valueReference="27" causality="output" variability="continuous" description="the car body's lateral displacement at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.y">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="trailing.y_dot" valueReference="28" causality="output" variability="continuous" description="the car body's lateral velocity at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.y_dot">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="trailing.z" valueReference="29" causality="output" variability="continuous" description="the car body's vertical displacement at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.z">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="trailing.z_dot" valueReference="30" causality="output" variability="continuous" description="the car body's vertical velocity at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.z_dot">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="trailing.psi" valueReference="31" causality="output" variability="continuous" description="the car body's yaw angle at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.psi">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="trailing.psi_dot" valueReference="32" causality="output" variability="continuous" description="the car body's yaw rate at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.psi_dot">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="trailing.phi" valueReference="33" causality="output" variability="continuous" description="the car body's roll angle at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.phi">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="trailing.phi_dot" valueReference="34" causality="output" variability="continuous" description="the car body's roll rate at the trailing bogie's reference point (x = -l, h_c below the centre of mass): wire it to the trailing bogie FMU's car_body.phi_dot">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="centre_of_mass.y" valueReference="35" causality="output" variability="continuous" description="lateral displacement of the car body's centre of mass">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="centre_of_mass.y_dot" valueReference="36" causality="output" variability="continuous" description="lateral velocity of the car body's centre of mass">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="centre_of_mass.z" valueReference="37" causality="output" variability="continuous" description="vertical displacement of the car body's centre of mass">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="centre_of_mass.z_dot" valueReference="38" causality="output" variability="continuous" description="vertical velocity of the car body's centre of mass">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="centre_of_mass.psi" valueReference="39" causality="output" variability="continuous" description="yaw angle of the car body's centre of mass">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="centre_of_mass.psi_dot" valueReference="40" causality="output" variability="continuous" description="yaw rate of the car body's centre of mass">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="centre_of_mass.phi" valueReference="41" causality="output" variability="continuous" description="roll angle of the car body's centre of mass">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="centre_of_mass.phi_dot" valueReference="42" causality="output" variability="continuous" description="roll rate of the car body's centre of mass">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="centre_of_mass.theta" valueReference="43" causality="output" variability="continuous" description="pitch angle of the car body's centre of mass">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="centre_of_mass.theta_dot" valueReference="44" causality="output" variability="continuous" description="pitch rate of the car body's centre of mass">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="V" valueReference="45" causality="input" variability="continuous" description="the speed V: on a track give it the bogies' V (wire or set the same value); the car body's distance along the track, its centrifugal and track-following terms follow it (docs/track.md); on the spec's straight it changes nothing">
      <Real unit="m/s" start="135"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="ramp_acceleration" valueReference="46" causality="parameter" variability="fixed" description="speed ramp: V(t) = V + ramp_acceleration*max(0, t - ramp_start_time), as the bogie FMUs' (give them the same)">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="ramp_start_time" valueReference="47" causality="parameter" variability="fixed" description="start time of the speed ramp">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="g" valueReference="48" causality="parameter" variability="fixed" description="gravity, in the car body's unbalanced lateral acceleration V^2 kappa - g phi_t on a track">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="h_P" valueReference="49" causality="parameter" variability="fixed" description="height of the bogies' reference points above the rails, r0 + h1 + h2 of the bogie FMUs (the spec's 0.425 + 0.0762 + 0.6584 m): on a track the rolls of the bogies' track systems move the car body's lateral position there by h_P times the difference in cant">
      <Real unit="m" start="1.1596"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="track" valueReference="58" causality="parameter" variability="fixed" description="path of a track file (JSON: straights, transitions, curves with cant; docs/track.md), absolute or relative to the working directory; empty: no track file; the car body takes its alignment (irregularities are the rails under the bogies' wheelsets)">
      <String start=""/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="curve_radius" valueReference="50" causality="parameter" variability="fixed" description="the common case of a track: a curve of this radius that goes on, after straight and transition; positive turns left (+y), negative right; 0: none, the straight track of the spec; give the bogie FMUs the same track, their track_start at track_start + l and track_start - l, and car_body_share = false">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="cant" valueReference="51" causality="parameter" variability="fixed" description="the curve's cant, positive raising the outer rail whichever way it turns (110 mm over the 1.5 m between the rails: 0.0733)">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="transition" valueReference="52" causality="parameter" variability="fixed" description="a transition (clothoid with a linear cant ramp) of this length before the curve, after the straight; 0: none (each bogie FMU bounds it by its wheelbase)">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="straight" valueReference="53" causality="parameter" variability="fixed" description="a straight of this length before the transition or the curve; 0: none">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="track_start" valueReference="54" causality="parameter" variability="fixed" description="the car body's centre's distance along the track at the start time (the leading bogie's at +l from it, the trailing one's at -l)">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="centre_of_mass.s" valueReference="55" causality="output" variability="continuous" description="the car body's centre's distance along the track (0 without a track)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="centre_of_mass.kappa" valueReference="56" causality="output" variability="continuous" description="the track's curvature at the car body's centre, positive turning left (0 without a track)">
      <Real unit="1/m"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="centre_of_mass.cant" valueReference="57" causality="output" variability="continuous" description="the track's cant at the car body's centre (0 without a track)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="time" valueReference="59" causality="independent" variability="continuous" description="simulation time">
      <Real unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <!-- Outputs: none depends on an input within zero time. Each is the state at the
       communication point; an input set there applies over the next step.
       InitialUnknowns: the motion at each bogie and the centre of mass's states depend
       on the start values and the geometry (l, h_c) only, never on the loads: a master
       sees no loop through the bogies at initialization either. On a track the motion
       at each bogie is taken into that bogie's track system: it depends on the track's
       parameters, on h_P, and its rates on V (docs/track.md); a track file's
       dependencies are those of the test's file, a curve under every body.
       tests/python/test_model_structure.py measures both against the FMU. -->
  <ModelStructure>
    <Outputs>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="20" dependencies="5 6 7 9 10 50 51 52 53 54 55 56"/>
      <Unknown index="21" dependencies="5 46 50 52 53 54 55 56"/>
      <Unknown index="22" dependencies="5 8 11"/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies="5 9 51 52 54 55 56"/>
      <Unknown index="25" dependencies="5 46 52 54 55 56"/>
      <Unknown index="26" dependencies="5 10 53 54 55 56"/>
      <Unknown index="27" dependencies="46 53 54"/>
      <Unknown index="28" dependencies="5 6 7 9 10 50 51 52 53 54 55 56"/>
      <Unknown index="29" dependencies="5 46 50 52 53 54 55 56"/>
      <Unknown index="30" dependencies="5 8 11"/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies="5 9 51 52 54 55 56"/>
      <Unknown index="33" dependencies="5 46 52 54 55 56"/>
      <Unknown index="34" dependencies="5 10 53 54 55 56"/>
      <Unknown index="35" dependencies="46 53 54"/>
      <Unknown index="36" dependencies="7"/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies="8"/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies="9"/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies="10"/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies="11"/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="57" dependencies="56"/>
      <Unknown index="58" dependencies="51 52 54 55 56"/>
      <Unknown index="59" dependencies="53 54 55 56"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
