<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="rate_gyro" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c07}"
  description="Rate gyro / generic single-axis rate sensor (20-gyros A.1)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="rate_gyro" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1/K"><BaseUnit K="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="s/m"><BaseUnit s="1" m="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="omega_b_x" valueReference="0" causality="input" variability="continuous" description="inertial angular rate on case axes, x (Earth rate included)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="omega_b_y" valueReference="1" causality="input" variability="continuous" description="inertial angular rate on case axes, y (Earth rate included)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="omega_b_z" valueReference="2" causality="input" variability="continuous" description="inertial angular rate on case axes, z (Earth rate included)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="f_b_x" valueReference="3" causality="input" variability="continuous" description="specific force on case axes, x">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="f_b_y" valueReference="4" causality="input" variability="continuous" description="specific force on case axes, y">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="f_b_z" valueReference="5" causality="input" variability="continuous" description="specific force on case axes, z">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="T_case" valueReference="6" causality="input" variability="continuous" description="case temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="power_on" valueReference="7" causality="input" variability="discrete" description="off: u = 0">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="run_index" valueReference="8" causality="input" variability="discrete" description="run (mounting) number: selects the per-run draw of scale factor and bias">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="S0" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="nominal scale factor, out/(rad/s)">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="A" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="scale-factor asymmetry: S+- = S0 (1 +- A/2)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="c2" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="quadratic nonlinearity, out/(rad/s)^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="c3" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="cubic nonlinearity, out/(rad/s)^3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="c4" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="quartic nonlinearity, out/(rad/s)^4">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="u0" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="zero signal (bias), out">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="d" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="dead-zone half-width">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="t_th" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="threshold (t_th >= d)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="h" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="play (hysteresis) half-width">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="kappa_S" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="relative scale-factor temperature coefficient">
      <Real unit="1/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="kappa_0" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="bias temperature coefficient, out/K">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="T0" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="reference temperature of kappa_S and kappa_0">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="omega_max" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="measuring range: output clipped beyond +-omega_max (0: no clipping)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="delta_y" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="IA misalignment toward case y">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="delta_z" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="IA misalignment toward case z">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="m_g_x" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="g-sensitivity of the input rate to f_b_x, (rad/s)/(m/s2)">
      <Real unit="s/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="m_g_y" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="g-sensitivity of the input rate to f_b_y, (rad/s)/(m/s2)">
      <Real unit="s/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="m_g_z" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="g-sensitivity of the input rate to f_b_z, (rad/s)/(m/s2)">
      <Real unit="s/m" start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="tau_th" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="lag from case to sensing element (0: none)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="allan_N" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="angle random walk, rad/sqrt(s) (white input rate)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="allan_B" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="bias instability of the input rate">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="allan_tau_B" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="bias-instability plateau tau">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="allan_K" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="rate random walk, rad/s/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="allan_R" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="rate ramp">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="allan_Q" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="angle quantisation (white errors of the accumulated angle)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="sigma_u" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="white output noise sigma per sample at fs, out">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="sigma_u0_run" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="run-to-run SD of the bias, out">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="sigma_S_run" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="run-to-run relative SD of the scale factor">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="rng_seed" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="fs" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="sample rate sigma_u refers to">
      <Real unit="Hz" start="100.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="output_kind" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="0 = voltage (V), 1 = current (A), 2 = frequency difference (Hz, counted pulses), 3 = phase difference (rad)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="u" valueReference="40" causality="output" variability="continuous" description="output (V, A, Hz or rad per output_kind)">
      <Real/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="T_sensor" valueReference="41" causality="output" variability="continuous" description="temperature of the sensing element">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="saturated" valueReference="42" causality="output" variability="discrete" description="input beyond the measuring range">
      <Boolean/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="omega_in" valueReference="43" causality="output" variability="continuous" description="noise-free input rate on the real IA (g-sensitivity included)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="allan_B_tau_min" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: start of the flat Allan floor (allan_B_tau_max not above 0: one Gauss-Markov process peaking at allan_tau_B)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="allan_B_tau_max" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: end of the flat Allan floor">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
