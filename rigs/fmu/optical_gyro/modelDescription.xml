<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="optical_gyro" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c07}"
  description="Fibre-optic (A.5) and ring laser (A.6, Adler lock-in, dither, counts) single-axis gyro"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="optical_gyro" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1/K"><BaseUnit K="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/(s.K)"><BaseUnit rad="1" s="-1" K="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="s2/rad2"><BaseUnit rad="-2" s="2"/></Unit>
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
    <ScalarVariable name="w_x" valueReference="3" causality="input" variability="continuous" description="inertial angular rate, body x (Earth rate included)">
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
    <ScalarVariable name="T" valueReference="6" causality="input" variability="continuous" description="case temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="gyro_type" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="0 = fibre-optic gyro (A.5), 1 = ring laser gyro (A.6)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="ia_x" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="input axis, body x component">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="ia_y" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="input axis, body y component">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="ia_z" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="input axis, body z component">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="fs" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="output sample rate the noise coefficients refer to">
      <Real unit="Hz" start="100.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="eps_S" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="scale-factor error, fraction (S = h (1 + eps_S))">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="asym" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="scale-factor asymmetry (S+ - S-)/S, fraction">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="nl3" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="cubic nonlinearity: + nl3 w^3 on the input rate">
      <Real unit="s2/rad2" start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="omega0" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="constant drift (bias) w0">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="bias_tc" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="bias temperature coefficient">
      <Real unit="rad/(s.K)" start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="sf_tc" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="scale-factor temperature coefficient, fraction/K">
      <Real unit="1/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="T_H" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="reference temperature of the tempcos">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="rate_range" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="output saturation / loss of fringe count beyond (0 = none)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="allan_Q" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="extra angle quantisation noise Q (white angle error, FOG); the RLG count quantisation is physical">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="allan_N" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="angle random walk N, rad/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="allan_B" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="bias instability B">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="allan_tau_B" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="bias-instability plateau tau">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="allan_K" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="rate random walk K, rad/s/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="allan_R" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="rate ramp R">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="L_fibre" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="FOG fibre length">
      <Real unit="m" start="1000.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="D_coil" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="FOG coil diameter">
      <Real unit="m" start="0.1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="wavelength" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="source wavelength (FOG 1550 nm; RLG He-Ne 632.8 nm)">
      <Real unit="m" start="1.55e-6"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="S_area" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="RLG enclosed area">
      <Real unit="m2" start="0.005625"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="L_path" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="RLG optical path length (perimeter)">
      <Real unit="m" start="0.3"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="k_c" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="RLG counts per fringe (1, 2 or 4)">
      <Integer start="4"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="Omega_L" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="RLG lock-in rate (Adler coupling)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="psi0" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="RLG backscatter phase">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="dither" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="RLG mechanical dither on">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="theta_A" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="RLG dither amplitude (100 arcsec)">
      <Real unit="rad" start="4.84813681109536e-4"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="f_d" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="RLG dither frequency">
      <Real unit="Hz" start="400.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="n_sub" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="RLG sub-steps per dither period">
      <Integer start="32"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="rng_seed" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="omega_out" valueReference="39" causality="output" variability="continuous" description="rate word: output angle increment / sample period (RLG dither-stripped)">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="dtheta" valueReference="40" causality="output" variability="continuous" description="output angle increment of the last sample (RLG dither-stripped)">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="counts" valueReference="41" causality="output" variability="continuous" description="RLG beat counts in the last sample (raw, with dither); FOG 0">
      <Real/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="h_nom" valueReference="42" causality="output" variability="continuous" description="nominal Sagnac factor: FOG rad per rad/s, RLG Hz per rad/s">
      <Real/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="allan_B_tau_min" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: start of the flat Allan floor (allan_B_tau_max not above 0: one Gauss-Markov process peaking at allan_tau_B)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="allan_B_tau_max" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: end of the flat Allan floor">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
