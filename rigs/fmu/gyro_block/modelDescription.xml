<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gyro_block" guid="{3d6b9e1a-7c42-4f0e-b8a5-2e9c41d7f613}"
  description="Block (triad) of mechanical gyros, each with its own axes and drift coefficients (20-gyros A.4)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="gyro_block" canHandleVariableCommunicationStepSize="true"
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
    <ScalarVariable name="f_x" valueReference="0" causality="input" variability="continuous" description="specific force, block x">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="f_y" valueReference="1" causality="input" variability="continuous" description="specific force, block y">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="f_z" valueReference="2" causality="input" variability="continuous" description="specific force, block z">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="w_x" valueReference="3" causality="input" variability="continuous" description="inertial angular rate, block x">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="w_y" valueReference="4" causality="input" variability="continuous" description="inertial angular rate, block y">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="w_z" valueReference="5" causality="input" variability="continuous" description="inertial angular rate, block z">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="T" valueReference="6" causality="input" variability="continuous" description="block temperature (not used by the drift model)">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="eO_1_1" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="gyro x: O axis, block component x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="eO_1_2" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="gyro x: O axis, block component y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="eO_1_3" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="gyro x: O axis, block component z">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="eI_1_1" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="gyro x: I axis, block component x">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="eI_1_2" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="gyro x: I axis, block component y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="eI_1_3" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="gyro x: I axis, block component z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="eS_1_1" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="gyro x: S axis, block component x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="eS_1_2" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="gyro x: S axis, block component y">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="eS_1_3" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="gyro x: S axis, block component z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="S_1" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="gyro x: scale factor, ou per rad/s">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="u0_1" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="gyro x: electrical null of the output, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="w0_1" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="gyro x: g-insensitive drift, rad/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="kO_1" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_O, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="kI_1" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_I, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="kS_1" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_S, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="kOS_1" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_O f_S, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="kSS_1" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_S^2, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="kIO_1" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_I f_O, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="kII_1" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_I^2, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="kIS_1" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="gyro x: drift per f_I f_S, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="eO_2_1" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="gyro y: O axis, block component x">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="eO_2_2" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="gyro y: O axis, block component y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="eO_2_3" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="gyro y: O axis, block component z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="eI_2_1" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="gyro y: I axis, block component x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="eI_2_2" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="gyro y: I axis, block component y">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="eI_2_3" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="gyro y: I axis, block component z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="eS_2_1" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="gyro y: S axis, block component x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="eS_2_2" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="gyro y: S axis, block component y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="eS_2_3" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="gyro y: S axis, block component z">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="S_2" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="gyro y: scale factor, ou per rad/s">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="u0_2" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="gyro y: electrical null of the output, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="w0_2" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="gyro y: g-insensitive drift, rad/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="kO_2" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_O, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="kI_2" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_I, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="kS_2" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_S, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="kOS_2" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_O f_S, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="kSS_2" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_S^2, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="kIO_2" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_I f_O, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="kII_2" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_I^2, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="kIS_2" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="gyro y: drift per f_I f_S, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="eO_3_1" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="gyro z: O axis, block component x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="eO_3_2" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="gyro z: O axis, block component y">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="eO_3_3" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="gyro z: O axis, block component z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="eI_3_1" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="gyro z: I axis, block component x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="eI_3_2" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="gyro z: I axis, block component y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="eI_3_3" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="gyro z: I axis, block component z">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="eS_3_1" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="gyro z: S axis, block component x">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="eS_3_2" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="gyro z: S axis, block component y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="eS_3_3" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="gyro z: S axis, block component z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="S_3" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="gyro z: scale factor, ou per rad/s">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="u0_3" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="gyro z: electrical null of the output, ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="w0_3" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="gyro z: g-insensitive drift, rad/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="kO_3" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_O, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="kI_3" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_I, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="kS_3" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_S, rad/s per m/s2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="kOS_3" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_O f_S, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="kSS_3" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_S^2, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="kIO_3" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_I f_O, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="kII_3" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_I^2, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="kIS_3" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="gyro z: drift per f_I f_S, rad/s per (m/s2)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="gyro_sigma" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="white noise sigma per sample at fs, ou (each gyro)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="fs" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="sample rate the sigma refers to (0: sigma per step)">
      <Real unit="Hz" start="100.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="gyro_allan_Q" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="quantisation of the integrated output, ou*s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="gyro_allan_N" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="white noise (angle random walk), ou*sqrt(s); adds to gyro_sigma">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="gyro_allan_B" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="bias instability (flicker floor), ou">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="gyro_allan_tau_B" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="single-GM bias instability peak tau (when gyro_allan_B_tau_max not above 0)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="gyro_allan_B_tau_min" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="flicker floor start">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="gyro_allan_B_tau_max" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="flicker floor end">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="gyro_allan_K" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="rate random walk, ou/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="gyro_allan_R" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="rate ramp, ou/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="rng_seed" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="gyro_x" valueReference="78" causality="output" variability="continuous" description="output of the gyro whose input axis is nearest block x, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="gyro_y" valueReference="79" causality="output" variability="continuous" description="output of the gyro whose input axis is nearest block y, ou">
      <Real/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="gyro_z" valueReference="80" causality="output" variability="continuous" description="output of the gyro whose input axis is nearest block z, ou">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
