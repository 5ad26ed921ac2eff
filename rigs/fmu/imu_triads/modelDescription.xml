<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="imu_triads" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c04}"
  description="IMU accelerometer and gyro triads (30-imu §1)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="imu_triads" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="f_x" valueReference="0" causality="input" variability="continuous" description="specific force, body x">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="f_y" valueReference="1" causality="input" variability="continuous" description="specific force, body y">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="f_z" valueReference="2" causality="input" variability="continuous" description="specific force, body z">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="w_x" valueReference="3" causality="input" variability="continuous" description="inertial angular rate, body x">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="w_y" valueReference="4" causality="input" variability="continuous" description="inertial angular rate, body y">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="w_z" valueReference="5" causality="input" variability="continuous" description="inertial angular rate, body z">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="T" valueReference="6" causality="input" variability="continuous" description="sensor temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="B_a_1" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias channel 1, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="B_a_2" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias channel 2, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="B_a_3" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias channel 3, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="K_11" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 1 col 1">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="K_12" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="K_13" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="K_21" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="K_22" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 2 col 2">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="K_23" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="K_31" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="K_32" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="K_33" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="accelerometer scale/cross-coupling, ou/(m/s2), row 3 col 3">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="M_11" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 1 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="M_12" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="M_13" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="M_21" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="M_22" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 2 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="M_23" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="M_31" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="M_32" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="M_33" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="accelerometer products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 3 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="N_11" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 1 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="N_12" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="N_13" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="N_21" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="N_22" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 2 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="N_23" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="N_31" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="N_32" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="N_33" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="accelerometer squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 3 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="B_w_1" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="gyro bias channel 1, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="B_w_2" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="gyro bias channel 2, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="B_w_3" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="gyro bias channel 3, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="S_11" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 1 col 1">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="S_12" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="S_13" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="S_21" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="S_22" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 2 col 2">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="S_23" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="S_31" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="S_32" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="S_33" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="gyro scale/cross-coupling, ou/(rad/s), row 3 col 3">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="Mg_11" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 1 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="Mg_12" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="Mg_13" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="Mg_21" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="Mg_22" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 2 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="Mg_23" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="Mg_31" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="Mg_32" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="Mg_33" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="gyro g-sensitivity, ou/(m/s2), row 3 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="M2g_11" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 1 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="M2g_12" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="M2g_13" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="M2g_21" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="M2g_22" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 2 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="M2g_23" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="M2g_31" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="M2g_32" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="M2g_33" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 products (fx fy, fy fz, fz fx), ou/(m/s2)^2, row 3 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="Mg2_11" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 1 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="Mg2_12" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 1 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="Mg2_13" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 1 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="Mg2_21" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 2 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="Mg2_22" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 2 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="Mg2_23" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 2 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="Mg2_31" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 3 col 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="Mg2_32" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 3 col 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="Mg2_33" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="gyro g^2 squares (fx^2, fy^2, fz^2), ou/(m/s2)^2, row 3 col 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="T_H" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="nominal temperature of the bias tempcos">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="B_a_tc_1" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias tempco channel 1, ou/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="B_a_tc_2" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias tempco channel 2, ou/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="B_a_tc_3" valueReference="79" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias tempco channel 3, ou/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="B_w_tc_1" valueReference="80" causality="parameter" variability="fixed" initial="exact" description="gyro bias tempco channel 1, ou/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="B_w_tc_2" valueReference="81" causality="parameter" variability="fixed" initial="exact" description="gyro bias tempco channel 2, ou/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="B_w_tc_3" valueReference="82" causality="parameter" variability="fixed" initial="exact" description="gyro bias tempco channel 3, ou/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="accel_sigma" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="accel white noise sigma per sample at fs, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="accel_allan_B" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="accel bias instability (flicker floor), ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="accel_allan_tau_B" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="accel single-GM bias instability peak tau (when accel_allan_B_tau_max not above 0)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="accel_allan_K" valueReference="86" causality="parameter" variability="fixed" initial="exact" description="accel random walk, ou/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="gyro_sigma" valueReference="87" causality="parameter" variability="fixed" initial="exact" description="gyro white noise sigma per sample at fs, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="gyro_allan_B" valueReference="88" causality="parameter" variability="fixed" initial="exact" description="gyro bias instability (flicker floor), ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="gyro_allan_tau_B" valueReference="89" causality="parameter" variability="fixed" initial="exact" description="gyro single-GM bias instability peak tau (when gyro_allan_B_tau_max not above 0)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="gyro_allan_K" valueReference="90" causality="parameter" variability="fixed" initial="exact" description="gyro random walk, ou/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="rng_seed" valueReference="91" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="fs" valueReference="92" causality="parameter" variability="fixed" initial="exact" description="sample rate the sigmas refer to (0: sigma per step)">
      <Real unit="Hz" start="100.0"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="accel_x" valueReference="93" causality="output" variability="continuous" description="accelerometer channel x, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="accel_y" valueReference="94" causality="output" variability="continuous" description="accelerometer channel y, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="accel_z" valueReference="95" causality="output" variability="continuous" description="accelerometer channel z, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="gyro_x" valueReference="96" causality="output" variability="continuous" description="gyro channel x, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="gyro_y" valueReference="97" causality="output" variability="continuous" description="gyro channel y, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="gyro_z" valueReference="98" causality="output" variability="continuous" description="gyro channel z, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="accel_allan_Q" valueReference="99" causality="parameter" variability="fixed" initial="exact" description="accel quantisation of the integrated output, ou*s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="accel_allan_N" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="accel white noise (velocity random walk), ou*sqrt(s); adds to accel_sigma">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="accel_allan_R" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="accel ramp, ou/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="accel_allan_B_tau_min" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="accel flicker floor start (accel_allan_B_tau_max not above 0: one GM at accel_allan_tau_B)">
      <Real unit="s" start="0.01"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="accel_allan_B_tau_max" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="accel flicker floor end">
      <Real unit="s" start="100000.0"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="gyro_allan_Q" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="gyro angle quantisation of the integrated output, ou*s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="gyro_allan_N" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="gyro white noise (angle random walk), ou*sqrt(s); adds to gyro_sigma">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="gyro_allan_R" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="gyro rate ramp, ou/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="gyro_allan_B_tau_min" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="gyro flicker floor start (gyro_allan_B_tau_max not above 0: one GM at gyro_allan_tau_B)">
      <Real unit="s" start="0.01"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="gyro_allan_B_tau_max" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="gyro flicker floor end">
      <Real unit="s" start="100000.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
