<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="shaker" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c11}"
  description="Electrodynamic shaker with closed-loop controller (01-equipment 5)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="shaker" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/A"><BaseUnit kg="1" m="1" s="-2" A="-1"/></Unit>
    <Unit name="H"><BaseUnit kg="1" m="2" s="-2" A="-2"/></Unit>
    <Unit name="Ohm"><BaseUnit kg="1" m="2" s="-3" A="-2"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd_mode" valueReference="0" causality="input" variability="discrete" description="0 idle, 1 sine dwell, 2 log sweep, 3 random, 4 shock">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="cmd_freq" valueReference="1" causality="input" variability="continuous" description="dwell frequency or sweep start frequency">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="cmd_sweep_k" valueReference="2" causality="input" variability="continuous" description="log sweep rate k = ln(2) oct/s">
      <Real unit="1/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="cmd_f_end" valueReference="3" causality="input" variability="continuous" description="sweep end frequency (the sweep holds there)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="cmd_level" valueReference="4" causality="input" variability="continuous" description="target control level: peak (sine, sweep, shock) or rms (random)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="cmd_t0" valueReference="5" causality="input" variability="continuous" description="time of the command (phase and sweep origin)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="par_rng_seed" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="par_m_armature" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="armature mass">
      <Real unit="kg" start="5.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="par_m_fixture" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="fixture mass">
      <Real unit="kg" start="2.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="par_m_payload" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="payload (DUT) mass">
      <Real unit="kg" start="0.5"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="par_h" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="suspension damping h">
      <Real unit="N.s/m" start="200.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="par_c" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="flexure stiffness c">
      <Real unit="N/m" start="200000.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="par_Bl" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="force factor B l">
      <Real unit="N/A" start="50.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="par_L" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="coil inductance">
      <Real unit="H" start="0.001"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="par_r" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="coil resistance">
      <Real unit="Ohm" start="0.5"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="par_U_max" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="amplifier voltage limit">
      <Real unit="V" start="150.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="par_I_max" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="amplifier current limit">
      <Real unit="A" start="100.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="par_x_max" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="displacement limit (half the stroke)">
      <Real unit="m" start="0.0125"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="par_v_max" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="velocity limit">
      <Real unit="m/s" start="1.5"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="par_F_max" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="rated sine force">
      <Real unit="N" start="5000.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="par_level_sigma" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="V1: relative control level error, one draw per command">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="par_ctrl_sens_error" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="V6: control accelerometer sensitivity error (relative)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="par_ctrl_phase_error" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="V6: control accelerometer phase error">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="par_ctrl_noise" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="control channel noise density, (m/s2)/sqrt(Hz)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="par_cross_ratio" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="V3: transverse acceleration per unit axial">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="par_cross_angle" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="V3: direction of the transverse motion (&lt; 0: random per run)">
      <Real unit="rad" start="-1.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="par_fix_fn" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="V5: fixture resonance (0: rigid)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="par_fix_q" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="V5: fixture quality factor">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="par_n_cycles" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="control update every n drive cycles">
      <Real start="4.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="par_gamma" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="control update exponent">
      <Real start="0.5"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="true_a" valueReference="30" causality="output" variability="continuous" description="true table acceleration at the control point (peak; rms for random)">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="meas_a" valueReference="31" causality="output" variability="continuous" description="control channel level">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="cur_freq" valueReference="32" causality="output" variability="continuous" description="current drive frequency">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="drive_U" valueReference="33" causality="output" variability="continuous" description="drive voltage amplitude">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="coil_i" valueReference="34" causality="output" variability="continuous" description="coil current amplitude">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="disp_pk" valueReference="35" causality="output" variability="continuous" description="table displacement amplitude">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="vel_pk" valueReference="36" causality="output" variability="continuous" description="table velocity amplitude">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="force_pk" valueReference="37" causality="output" variability="continuous" description="moving-mass force amplitude">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="cross_1" valueReference="38" causality="output" variability="continuous" description="transverse ratio along the first perpendicular">
      <Real/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="cross_2" valueReference="39" causality="output" variability="continuous" description="transverse ratio along the second perpendicular">
      <Real/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="ctrl_gain" valueReference="40" causality="output" variability="continuous" description="control channel: measured over true">
      <Real/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="sts_level_reached" valueReference="41" causality="output" variability="discrete" description="control level within 1 % of the target">
      <Boolean/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="sts_alarm" valueReference="42" causality="output" variability="discrete" description="a limit was hit (stroke, velocity, force, voltage, current): drive held at the limit">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
