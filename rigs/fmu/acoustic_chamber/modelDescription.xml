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
    <!-- index 27 -->
    <ScalarVariable name="cmd_shape" valueReference="26" causality="input" variability="continuous" description="1 while cmd_slope sets the power-law exponent across the rig band (a named spectrum shape); 0: par_slope">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="cmd_slope" valueReference="27" causality="input" variability="continuous" description="commanded pressure PSD exponent of a named shape (-1 pink, 0 white)">
      <Real start="-1.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="cmd_nbands" valueReference="28" causality="input" variability="continuous" description="number of commanded band levels (0: a power law across the rig band)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="cmd_band_ratio" valueReference="29" causality="input" variability="continuous" description="ratio of adjacent band centres: 2 octave, 2^(1/3) third-octave (edges at the centre over and times its square root)">
      <Real start="2.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="cmd_band_fc_1" valueReference="30" causality="input" variability="continuous" description="centre frequency of commanded band 1">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="cmd_band_fc_2" valueReference="31" causality="input" variability="continuous" description="centre frequency of commanded band 2">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="cmd_band_fc_3" valueReference="32" causality="input" variability="continuous" description="centre frequency of commanded band 3">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="cmd_band_fc_4" valueReference="33" causality="input" variability="continuous" description="centre frequency of commanded band 4">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="cmd_band_fc_5" valueReference="34" causality="input" variability="continuous" description="centre frequency of commanded band 5">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="cmd_band_fc_6" valueReference="35" causality="input" variability="continuous" description="centre frequency of commanded band 6">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="cmd_band_fc_7" valueReference="36" causality="input" variability="continuous" description="centre frequency of commanded band 7">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="cmd_band_fc_8" valueReference="37" causality="input" variability="continuous" description="centre frequency of commanded band 8">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="cmd_band_fc_9" valueReference="38" causality="input" variability="continuous" description="centre frequency of commanded band 9">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="cmd_band_fc_10" valueReference="39" causality="input" variability="continuous" description="centre frequency of commanded band 10">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="cmd_band_fc_11" valueReference="40" causality="input" variability="continuous" description="centre frequency of commanded band 11">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="cmd_band_fc_12" valueReference="41" causality="input" variability="continuous" description="centre frequency of commanded band 12">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="cmd_band_fc_13" valueReference="42" causality="input" variability="continuous" description="centre frequency of commanded band 13">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="cmd_band_fc_14" valueReference="43" causality="input" variability="continuous" description="centre frequency of commanded band 14">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="cmd_band_fc_15" valueReference="44" causality="input" variability="continuous" description="centre frequency of commanded band 15">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="cmd_band_fc_16" valueReference="45" causality="input" variability="continuous" description="centre frequency of commanded band 16">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="cmd_band_fc_17" valueReference="46" causality="input" variability="continuous" description="centre frequency of commanded band 17">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="cmd_band_fc_18" valueReference="47" causality="input" variability="continuous" description="centre frequency of commanded band 18">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="cmd_band_fc_19" valueReference="48" causality="input" variability="continuous" description="centre frequency of commanded band 19">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="cmd_band_fc_20" valueReference="49" causality="input" variability="continuous" description="centre frequency of commanded band 20">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="cmd_band_fc_21" valueReference="50" causality="input" variability="continuous" description="centre frequency of commanded band 21">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="cmd_band_fc_22" valueReference="51" causality="input" variability="continuous" description="centre frequency of commanded band 22">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="cmd_band_fc_23" valueReference="52" causality="input" variability="continuous" description="centre frequency of commanded band 23">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="cmd_band_fc_24" valueReference="53" causality="input" variability="continuous" description="centre frequency of commanded band 24">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="cmd_band_spl_1" valueReference="54" causality="input" variability="continuous" description="commanded level of band 1 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="cmd_band_spl_2" valueReference="55" causality="input" variability="continuous" description="commanded level of band 2 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="cmd_band_spl_3" valueReference="56" causality="input" variability="continuous" description="commanded level of band 3 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="cmd_band_spl_4" valueReference="57" causality="input" variability="continuous" description="commanded level of band 4 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="cmd_band_spl_5" valueReference="58" causality="input" variability="continuous" description="commanded level of band 5 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="cmd_band_spl_6" valueReference="59" causality="input" variability="continuous" description="commanded level of band 6 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="cmd_band_spl_7" valueReference="60" causality="input" variability="continuous" description="commanded level of band 7 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="cmd_band_spl_8" valueReference="61" causality="input" variability="continuous" description="commanded level of band 8 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="cmd_band_spl_9" valueReference="62" causality="input" variability="continuous" description="commanded level of band 9 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="cmd_band_spl_10" valueReference="63" causality="input" variability="continuous" description="commanded level of band 10 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="cmd_band_spl_11" valueReference="64" causality="input" variability="continuous" description="commanded level of band 11 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="cmd_band_spl_12" valueReference="65" causality="input" variability="continuous" description="commanded level of band 12 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="cmd_band_spl_13" valueReference="66" causality="input" variability="continuous" description="commanded level of band 13 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="cmd_band_spl_14" valueReference="67" causality="input" variability="continuous" description="commanded level of band 14 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="cmd_band_spl_15" valueReference="68" causality="input" variability="continuous" description="commanded level of band 15 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="cmd_band_spl_16" valueReference="69" causality="input" variability="continuous" description="commanded level of band 16 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="cmd_band_spl_17" valueReference="70" causality="input" variability="continuous" description="commanded level of band 17 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="cmd_band_spl_18" valueReference="71" causality="input" variability="continuous" description="commanded level of band 18 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="cmd_band_spl_19" valueReference="72" causality="input" variability="continuous" description="commanded level of band 19 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="cmd_band_spl_20" valueReference="73" causality="input" variability="continuous" description="commanded level of band 20 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="cmd_band_spl_21" valueReference="74" causality="input" variability="continuous" description="commanded level of band 21 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="cmd_band_spl_22" valueReference="75" causality="input" variability="continuous" description="commanded level of band 22 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="cmd_band_spl_23" valueReference="76" causality="input" variability="continuous" description="commanded level of band 23 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="cmd_band_spl_24" valueReference="77" causality="input" variability="continuous" description="commanded level of band 24 (dB SPL; the shape: the overall is cmd_spl)">
      <Real unit="dB" start="0.0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="cmd_f_lo" valueReference="78" causality="input" variability="continuous" description="commanded lower band edge (a controller's band; 0: par_f_lo)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="cmd_f_hi" valueReference="79" causality="input" variability="continuous" description="commanded upper band edge (0: par_f_hi)">
      <Real unit="Hz" start="0.0"/>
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
