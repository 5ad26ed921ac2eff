<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="dtg" guid="{3b6f0d2e-9c1a-4e57-b0d4-6a2f8e1c7d35}"
  description="Dynamically tuned gyro, two-axis, torque feedback (rebalance loop), ten drift terms per channel"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="dtg" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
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
    <ScalarVariable name="f_x" valueReference="0" causality="input" variability="continuous" description="specific force, case x">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="f_y" valueReference="1" causality="input" variability="continuous" description="specific force, case y (spin axis)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="f_z" valueReference="2" causality="input" variability="continuous" description="specific force, case z">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="w_x" valueReference="3" causality="input" variability="continuous" description="inertial rate, case x">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="w_y" valueReference="4" causality="input" variability="continuous" description="inertial rate, case y">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="w_z" valueReference="5" causality="input" variability="continuous" description="inertial rate, case z">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="T" valueReference="6" causality="input" variability="continuous" description="case temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="dX0" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="channel X: bias, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="dXx" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_x, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="dXy" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_y, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="dXz" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_z, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="dXxy" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_x f_y, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="dXyz" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_y f_z, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="dXzx" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_z f_x, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="dXxx" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_x^2, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="dXyy" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_y^2, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="dXzz" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="channel X: drift per f_z^2, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="dZ0" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="channel Z: bias, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="dZx" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_x, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="dZy" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_y, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="dZz" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_z, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="dZxy" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_x f_y, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="dZyz" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_y f_z, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="dZzx" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_z f_x, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="dZxx" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_x^2, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="dZyy" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_y^2, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="dZzz" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="channel Z: drift per f_z^2, rad/s per (m/s2)^n">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="S_TM_x" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="torquer conversion channel X, rad/s per A">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="S_TM_z" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="torquer conversion channel Z, rad/s per A">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="tau_loop" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="time constant of the closed rebalance loop">
      <Real unit="s" start="0.01"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="allan_N" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="angle random walk, rad/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="allan_B" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="bias instability, rad/s">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="allan_tau_B" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="bias-instability plateau tau">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="allan_K" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="rate random walk, rad/s/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="rng_seed" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="rate_x" valueReference="35" causality="output" variability="continuous" description="indicated rate channel X (S_TM_x i_x), rad/s">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="rate_z" valueReference="36" causality="output" variability="continuous" description="indicated rate channel Z (S_TM_z i_z), rad/s">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="i_x" valueReference="37" causality="output" variability="continuous" description="torquer current channel X, A">
      <Real/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="i_z" valueReference="38" causality="output" variability="continuous" description="torquer current channel Z, A">
      <Real/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="allan_Q" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="angle quantisation (white errors of the integrated rate), rad">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="allan_R" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="rate ramp, rad/s2">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="allan_B_tau_min" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: start of the flat Allan floor (allan_B_tau_max not above 0: one Gauss-Markov process peaking at allan_tau_B)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="allan_B_tau_max" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: end of the flat Allan floor">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
