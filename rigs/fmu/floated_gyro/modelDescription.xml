<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="floated_gyro" guid="{3b1d7c2e-5f0a-4d8e-9c61-2a7f4e9b0d15}"
  description="Floated single-degree-of-freedom gyro (20-gyros 0.3, A.2)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="floated_gyro" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m.s"><BaseUnit kg="1" m="2" s="-1"/></Unit>
    <Unit name="N.m/A"><BaseUnit kg="1" m="2" s="-2" A="-1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="V/rad"><BaseUnit kg="1" m="2" s="-3" A="-1" rad="-1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/m"><BaseUnit rad="1" m="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s.5"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s1.5"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="s3/m2"><BaseUnit rad="1" s="3" m="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="f_x" valueReference="0" causality="input" variability="continuous" description="specific force on case axis x (O)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="f_y" valueReference="1" causality="input" variability="continuous" description="specific force on case axis y (I)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="f_z" valueReference="2" causality="input" variability="continuous" description="specific force on case axis z (S)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="w_x" valueReference="3" causality="input" variability="continuous" description="absolute angular rate on case axis x (O)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="w_y" valueReference="4" causality="input" variability="continuous" description="absolute angular rate on case axis y (I)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="w_z" valueReference="5" causality="input" variability="continuous" description="absolute angular rate on case axis z (S)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="T" valueReference="6" causality="input" variability="continuous" description="case temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="i_cmd" valueReference="7" causality="input" variability="continuous" description="torquer command current (open_loop mode)">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="mode" valueReference="8" causality="input" variability="discrete" description="operating mode: 0 open_loop, 1 torque_feedback, 2 servo">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="H" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="angular momentum of the rotor">
      <Real unit="N.m.s" start="0.05"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="I_float" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="float inertia about the OA">
      <Real unit="kg.m2" start="2e-05"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="f_d" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="float damping about the OA">
      <Real unit="N.m.s" start="0.02"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="c_spring" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="float spring stiffness (0: rate-integrating)">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="k_PO" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="pickoff gain">
      <Real unit="V/rad" start="20.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="k_TM" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="torquer gain">
      <Real unit="N.m/A" start="0.002"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="tf_bandwidth" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="torque-feedback loop bandwidth">
      <Real unit="Hz" start="20.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="w0" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="bias (g-insensitive drift)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="kO" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="drift per OA specific force [(rad/s)/(m/s2)]">
      <Real unit="rad/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="kI" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="drift per IA specific force [(rad/s)/(m/s2)]">
      <Real unit="rad/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="kS" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="drift per SA specific force [(rad/s)/(m/s2)]">
      <Real unit="rad/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="kOS" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="drift per fO fS [(rad/s)/(m/s2)^2]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="kSS" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="drift per fS^2 [(rad/s)/(m/s2)^2]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="kIO" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="drift per fI fO [(rad/s)/(m/s2)^2]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="kII" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="drift per fI^2 [(rad/s)/(m/s2)^2]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="kIS" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="drift per fI fS [(rad/s)/(m/s2)^2]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="drift_N" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="drift noise: angle random walk N [rad/sqrt(s)]">
      <Real unit="rad/s.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="drift_B" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="drift noise: bias instability B (one Gauss-Markov process)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="drift_tau_B" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="correlation time of the bias-instability process">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="drift_K" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="drift noise: rate random walk K [rad/s/sqrt(s)]">
      <Real unit="rad/s1.5" start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="drift_R" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="drift ramp R">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="i_sigma" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="torquer-current read noise per sample at fs">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="fs" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="sample rate the read noise refers to">
      <Real unit="Hz" start="100.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="rng_seed" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="seed of the noise generators">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="omega_float" valueReference="33" causality="output" variability="continuous" description="rate the float integrates: w_I + drift + drift noise">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="i_tm" valueReference="34" causality="output" variability="continuous" description="torquer current">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="omega_ind" valueReference="35" causality="output" variability="continuous" description="indicated rate -k_TM i / H">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="beta" valueReference="36" causality="output" variability="continuous" description="float angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="u_po" valueReference="37" causality="output" variability="continuous" description="pickoff output k_PO beta">
      <Real unit="V"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
