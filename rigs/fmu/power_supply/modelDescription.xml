<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="power_supply" guid="{f0b4d3f5-455b-5670-b03e-f20c82a16b6a}"
  description="Programmable DC power supply of the DUT (01-equipment 2.12)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="power_supply" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="Ohm"><BaseUnit kg="1" m="2" s="-3" A="-2"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd_V" valueReference="0" causality="input" variability="continuous" description="commanded output voltage">
      <Real unit="V" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="cmd_on" valueReference="1" causality="input" variability="discrete" description="output on">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="par_V_gain_error" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="relative error of the output voltage">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="par_V_offset" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="output voltage offset">
      <Real unit="V" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="par_V_noise" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="voltage readback noise">
      <Real unit="V" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="par_tau" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="output settling time constant (0: instant)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="par_R_load" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="load resistance of the DUT, for the current readback">
      <Real unit="Ohm" start="100.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="par_settle_tol" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="settled tolerance">
      <Real unit="V" start="1e-06"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="par_rng_seed" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="seed of the readback noise">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="true_V" valueReference="9" causality="output" variability="continuous" description="true output voltage">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="meas_V" valueReference="10" causality="output" variability="continuous" description="voltage readback">
      <Real unit="V"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="meas_I" valueReference="11" causality="output" variability="continuous" description="current readback">
      <Real unit="A"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="sts_settled" valueReference="12" causality="output" variability="discrete" description="output settled at the command">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
