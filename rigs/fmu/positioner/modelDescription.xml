<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="positioner" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c01}"
  description="Rotary positioner, 1..3 axes (01-equipment §3)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="positioner" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="par_n_axes" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="number of active axes 1..3 (1 = dividing head / single-axis table)">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="par_rng_seed" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="par_tilt_x" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="E5 base (spindle) tilt about x; used by the rig kinematics, not by the FMU">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="par_tilt_y" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="E5 base (spindle) tilt about y; used by the rig kinematics, not by the FMU">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="par_dt_internal" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="internal substep used when disturbances are active">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="cmd_mode_1" valueReference="5" causality="input" variability="discrete" description="0 = position, 1 = rate, 2 = stop (decelerate at par_accel_max and hold)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="cmd_angle_1" valueReference="6" causality="input" variability="continuous" description="position-mode target angle (multi-turn)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="cmd_rate_1" valueReference="7" causality="input" variability="continuous" description="rate-mode rate; in position mode the slew-rate limit (&lt;= 0: par_rate_max)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="cmd_accel_1" valueReference="8" causality="input" variability="continuous" description="acceleration limit of the move or ramp (&lt;= 0: par_accel_max)">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="par_rate_max_1" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="declared maximum rate">
      <Real unit="rad/s" start="6.981317007977318"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="par_accel_max_1" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="declared maximum acceleration">
      <Real unit="rad/s2" start="3.490658503988659"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="par_angle0_1" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="initial angle">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="par_wn_1" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="tracking-loop natural frequency">
      <Real unit="rad/s" start="62.83185307179586"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="par_zeta_1" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="tracking-loop damping ratio">
      <Real start="0.8"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="par_zero_offset_1" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="E1 encoder zero offset: true = meas + offset">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="par_angle_sigma_1" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="E2 setting error sigma, new draw per position move">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="par_encoder_lsb_1" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="E3 readout quantisation step (0 = none)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="par_readout_noise_1" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="E3 readout noise sigma per sample">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="par_scale_error_1" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="E4/E8 constant relative scale error of true angle and rate">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="par_rate_noise_1" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="meas_rate noise sigma per sample">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="par_dist_accel_1" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="E8 white acceleration disturbance d(t), sigma per internal substep">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="par_ripple_1" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="E8 once-per-rev acceleration ripple amplitude">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="par_ripple_phase_1" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="E8 ripple phase">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="par_pos_tol_1" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="in-position tolerance on |meas_angle - target| (at least one encoder LSB)">
      <Real unit="rad" start="1e-05"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="true_angle_1" valueReference="24" causality="output" variability="continuous" description="true axis angle (E1, E2, E4 included)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="true_rate_1" valueReference="25" causality="output" variability="continuous" description="true axis rate">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="true_accel_1" valueReference="26" causality="output" variability="continuous" description="true axis acceleration">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="meas_angle_1" valueReference="27" causality="output" variability="continuous" description="encoder reading (E3)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="meas_rate_1" valueReference="28" causality="output" variability="continuous" description="rate reading">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="sts_in_position_1" valueReference="29" causality="output" variability="discrete" description="position mode, reference finished, |meas - target| within tolerance, at rest">
      <Boolean/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="sts_rate_stable_1" valueReference="30" causality="output" variability="discrete" description="ramp finished and rate within max(1e-4 |w|, 0.001 deg/s) of the command">
      <Boolean/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="cmd_mode_2" valueReference="31" causality="input" variability="discrete" description="0 = position, 1 = rate, 2 = stop (decelerate at par_accel_max and hold)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="cmd_angle_2" valueReference="32" causality="input" variability="continuous" description="position-mode target angle (multi-turn)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="cmd_rate_2" valueReference="33" causality="input" variability="continuous" description="rate-mode rate; in position mode the slew-rate limit (&lt;= 0: par_rate_max)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="cmd_accel_2" valueReference="34" causality="input" variability="continuous" description="acceleration limit of the move or ramp (&lt;= 0: par_accel_max)">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="par_rate_max_2" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="declared maximum rate">
      <Real unit="rad/s" start="6.981317007977318"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="par_accel_max_2" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="declared maximum acceleration">
      <Real unit="rad/s2" start="3.490658503988659"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="par_angle0_2" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="initial angle">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="par_wn_2" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="tracking-loop natural frequency">
      <Real unit="rad/s" start="62.83185307179586"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="par_zeta_2" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="tracking-loop damping ratio">
      <Real start="0.8"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="par_zero_offset_2" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="E1 encoder zero offset: true = meas + offset">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="par_angle_sigma_2" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="E2 setting error sigma, new draw per position move">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="par_encoder_lsb_2" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="E3 readout quantisation step (0 = none)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="par_readout_noise_2" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="E3 readout noise sigma per sample">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="par_scale_error_2" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="E4/E8 constant relative scale error of true angle and rate">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="par_rate_noise_2" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="meas_rate noise sigma per sample">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="par_dist_accel_2" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="E8 white acceleration disturbance d(t), sigma per internal substep">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="par_ripple_2" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="E8 once-per-rev acceleration ripple amplitude">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="par_ripple_phase_2" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="E8 ripple phase">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="par_pos_tol_2" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="in-position tolerance on |meas_angle - target| (at least one encoder LSB)">
      <Real unit="rad" start="1e-05"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="true_angle_2" valueReference="50" causality="output" variability="continuous" description="true axis angle (E1, E2, E4 included)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="true_rate_2" valueReference="51" causality="output" variability="continuous" description="true axis rate">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="true_accel_2" valueReference="52" causality="output" variability="continuous" description="true axis acceleration">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="meas_angle_2" valueReference="53" causality="output" variability="continuous" description="encoder reading (E3)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="meas_rate_2" valueReference="54" causality="output" variability="continuous" description="rate reading">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="sts_in_position_2" valueReference="55" causality="output" variability="discrete" description="position mode, reference finished, |meas - target| within tolerance, at rest">
      <Boolean/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="sts_rate_stable_2" valueReference="56" causality="output" variability="discrete" description="ramp finished and rate within max(1e-4 |w|, 0.001 deg/s) of the command">
      <Boolean/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="cmd_mode_3" valueReference="57" causality="input" variability="discrete" description="0 = position, 1 = rate, 2 = stop (decelerate at par_accel_max and hold)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="cmd_angle_3" valueReference="58" causality="input" variability="continuous" description="position-mode target angle (multi-turn)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="cmd_rate_3" valueReference="59" causality="input" variability="continuous" description="rate-mode rate; in position mode the slew-rate limit (&lt;= 0: par_rate_max)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="cmd_accel_3" valueReference="60" causality="input" variability="continuous" description="acceleration limit of the move or ramp (&lt;= 0: par_accel_max)">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="par_rate_max_3" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="declared maximum rate">
      <Real unit="rad/s" start="6.981317007977318"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="par_accel_max_3" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="declared maximum acceleration">
      <Real unit="rad/s2" start="3.490658503988659"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="par_angle0_3" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="initial angle">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="par_wn_3" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="tracking-loop natural frequency">
      <Real unit="rad/s" start="62.83185307179586"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="par_zeta_3" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="tracking-loop damping ratio">
      <Real start="0.8"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="par_zero_offset_3" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="E1 encoder zero offset: true = meas + offset">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="par_angle_sigma_3" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="E2 setting error sigma, new draw per position move">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="par_encoder_lsb_3" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="E3 readout quantisation step (0 = none)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="par_readout_noise_3" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="E3 readout noise sigma per sample">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="par_scale_error_3" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="E4/E8 constant relative scale error of true angle and rate">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="par_rate_noise_3" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="meas_rate noise sigma per sample">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="par_dist_accel_3" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="E8 white acceleration disturbance d(t), sigma per internal substep">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="par_ripple_3" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="E8 once-per-rev acceleration ripple amplitude">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="par_ripple_phase_3" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="E8 ripple phase">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="par_pos_tol_3" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="in-position tolerance on |meas_angle - target| (at least one encoder LSB)">
      <Real unit="rad" start="1e-05"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="true_angle_3" valueReference="76" causality="output" variability="continuous" description="true axis angle (E1, E2, E4 included)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="true_rate_3" valueReference="77" causality="output" variability="continuous" description="true axis rate">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="true_accel_3" valueReference="78" causality="output" variability="continuous" description="true axis acceleration">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="meas_angle_3" valueReference="79" causality="output" variability="continuous" description="encoder reading (E3)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="meas_rate_3" valueReference="80" causality="output" variability="continuous" description="rate reading">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="sts_in_position_3" valueReference="81" causality="output" variability="discrete" description="position mode, reference finished, |meas - target| within tolerance, at rest">
      <Boolean/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="sts_rate_stable_3" valueReference="82" causality="output" variability="discrete" description="ramp finished and rate within max(1e-4 |w|, 0.001 deg/s) of the command">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
