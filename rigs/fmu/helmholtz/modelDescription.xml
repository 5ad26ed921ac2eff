<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="helmholtz" guid="{2fa886a0-fe28-5e0b-ab3f-92ff8bee48c7}"
  description="Three-axis Helmholtz coil set (01-equipment 8)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="helmholtz" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="T"><BaseUnit kg="1" s="-2" A="-1"/></Unit>
    <Unit name="T/A"><BaseUnit kg="1" s="-2" A="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd_I_1" valueReference="0" causality="input" variability="continuous" description="commanded current of coil pair 1">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="cmd_I_2" valueReference="1" causality="input" variability="continuous" description="commanded current of coil pair 2">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="cmd_I_3" valueReference="2" causality="input" variability="continuous" description="commanded current of coil pair 3">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="par_coil_constant_1" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="nominal (calibrated) coil constant of pair 1">
      <Real unit="T/A" start="0.0001"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="par_coil_constant_2" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="nominal (calibrated) coil constant of pair 2">
      <Real unit="T/A" start="0.0001"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="par_coil_constant_3" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="nominal (calibrated) coil constant of pair 3">
      <Real unit="T/A" start="0.0001"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="par_coil_constant_error_1" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="H1: relative error of the coil constant of pair 1">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="par_coil_constant_error_2" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="H1: relative error of the coil constant of pair 2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="par_coil_constant_error_3" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="H1: relative error of the coil constant of pair 3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="par_B_amb_1" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="H4: residual ambient field along pair 1">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="par_B_amb_2" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="H4: residual ambient field along pair 2">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="par_B_amb_3" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="H4: residual ambient field along pair 3">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="par_tau" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="H6: inductive lag L/R of every pair (0: none)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="par_I_noise" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="H5: current readback noise">
      <Real unit="A" start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="par_settle_tol" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="field_settled tolerance on the current">
      <Real unit="A" start="1e-06"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="par_rng_seed" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="seed of the readback noise">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="true_I_1" valueReference="16" causality="output" variability="continuous" description="true current of pair 1">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="true_I_2" valueReference="17" causality="output" variability="continuous" description="true current of pair 2">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="true_I_3" valueReference="18" causality="output" variability="continuous" description="true current of pair 3">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="meas_I_1" valueReference="19" causality="output" variability="continuous" description="current readback of pair 1">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="meas_I_2" valueReference="20" causality="output" variability="continuous" description="current readback of pair 2">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="meas_I_3" valueReference="21" causality="output" variability="continuous" description="current readback of pair 3">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="true_B_1" valueReference="22" causality="output" variability="continuous" description="true field along pair 1 (coil frame)">
      <Real unit="T"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="true_B_2" valueReference="23" causality="output" variability="continuous" description="true field along pair 2 (coil frame)">
      <Real unit="T"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="true_B_3" valueReference="24" causality="output" variability="continuous" description="true field along pair 3 (coil frame)">
      <Real unit="T"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="sts_field_settled" valueReference="25" causality="output" variability="discrete" description="every current at its command">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
