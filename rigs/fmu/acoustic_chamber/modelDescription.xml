<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="acoustic_chamber" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c12}"
  description="Acoustic chamber or horn stand: SPL to pressure, band spectrum (01-equipment 10)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="acoustic_chamber" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="dB"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd_spl" valueReference="0" causality="input" variability="continuous" description="commanded overall sound pressure level (dB SPL; 0: source off)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="par_rng_seed" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="par_tau" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="first-order lag of each band level">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="par_f_lo" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="lower edge of the rig band">
      <Real unit="Hz" start="45.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="par_f_hi" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="upper edge of the rig band">
      <Real unit="Hz" start="10000.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="par_slope" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="pressure PSD exponent (-1: pink, equal level per octave)">
      <Real start="-1.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="par_band_error" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="A1: band level error within the reproduction accuracy (sigma, one draw per run)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="par_spatial_error" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="A2: microphone-to-DUT level difference (constant per mount)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="par_mic_error" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="A3: microphone sensitivity error">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="par_fluct" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="A4: level fluctuation (sigma per step)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="par_stable_band" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="spl_stable: within this band of the command">
      <Real unit="dB" start="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="true_p_rms" valueReference="11" causality="output" variability="continuous" description="rms pressure at the DUT">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="true_spl" valueReference="12" causality="output" variability="continuous" description="level at the DUT">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="meas_spl" valueReference="13" causality="output" variability="continuous" description="control microphone level">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="f_lo" valueReference="14" causality="output" variability="continuous" description="band lower edge">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="f_hi" valueReference="15" causality="output" variability="continuous" description="band upper edge">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="slope" valueReference="16" causality="output" variability="continuous" description="PSD exponent">
      <Real/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="band_spl_1" valueReference="17" causality="output" variability="continuous" description="octave band level at 63 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="band_spl_2" valueReference="18" causality="output" variability="continuous" description="octave band level at 125 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="band_spl_3" valueReference="19" causality="output" variability="continuous" description="octave band level at 250 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="band_spl_4" valueReference="20" causality="output" variability="continuous" description="octave band level at 500 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="band_spl_5" valueReference="21" causality="output" variability="continuous" description="octave band level at 1000 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="band_spl_6" valueReference="22" causality="output" variability="continuous" description="octave band level at 2000 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="band_spl_7" valueReference="23" causality="output" variability="continuous" description="octave band level at 4000 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="band_spl_8" valueReference="24" causality="output" variability="continuous" description="octave band level at 8000 Hz (microphone)">
      <Real unit="dB"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="sts_spl_stable" valueReference="25" causality="output" variability="discrete" description="microphone level within par_stable_band of the command">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
