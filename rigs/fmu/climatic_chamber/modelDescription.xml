<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="climatic_chamber" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c02}"
  description="Climatic chamber, three-node thermal network (01-equipment §11)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="climatic_chamber" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="J/K"><BaseUnit kg="1" m="2" s="-2" K="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="K/s"><BaseUnit K="1" s="-1"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="W/K"><BaseUnit kg="1" m="2" s="-3" K="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="1.0"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd_T_set" valueReference="0" causality="input" variability="continuous" description="target temperature (&lt;= 0: hold the active setpoint)">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="cmd_ramp" valueReference="1" causality="input" variability="continuous" description="setpoint ramp rate (&lt;= 0: par_ramp_max; clipped to it)">
      <Real unit="K/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="par_rng_seed" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="par_T_env" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="ambient temperature outside the walls">
      <Real unit="K" start="296.15"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="par_T_air0" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="initial air temperature (&lt;= 0: par_T_env)">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="par_T_wall0" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="initial wall temperature (&lt;= 0: par_T_env)">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="par_T_out0" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="initial OUT temperature (&lt;= 0: par_T_env)">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="par_C_air" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="heat capacity of the air node">
      <Real unit="J/K" start="5000.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="par_C_wall" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="heat capacity of the walls">
      <Real unit="J/K" start="10000.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="par_C_out" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="heat capacity of OUT plus fixture">
      <Real unit="J/K" start="600.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="par_G_aw" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="conductance air - walls">
      <Real unit="W/K" start="50.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="par_G_ao" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="conductance air - OUT">
      <Real unit="W/K" start="1.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="par_G_we" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="conductance walls - environment">
      <Real unit="W/K" start="5.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="par_tau_out" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="T3 OUT time constant; &gt; 0 overrides par_G_ao = par_C_out / par_tau_out">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="par_P_out" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="T3 OUT self-heating when powered">
      <Real unit="W" start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="par_P_heat_max" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="heater power at 100 % duty">
      <Real unit="W" start="3000.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="par_Q_cool_single" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="single-stage refrigeration capacity (on/off)">
      <Real unit="W" start="1500.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="par_Q_cool_cascade" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="cascade refrigeration capacity">
      <Real unit="W" start="2000.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="par_cascade_half" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="one capillary switched off: cascade capacity halved">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="par_stage_logic" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="textbook stage selection; false = ideal proportional cooler of cascade capacity">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="par_T_stage_low" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="below: cascade stage">
      <Real unit="K" start="268.15"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="par_T_stage_high" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="above: heater only">
      <Real unit="K" start="323.15"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="par_hyst" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="compressor on/off hysteresis (single stage)">
      <Real unit="K" start="0.5"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="par_ramp_max" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="maximum setpoint ramp rate (0 = unlimited)">
      <Real unit="K/s" start="0.08333333333333333"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="par_Kp" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="PI controller gain">
      <Real unit="W/K" start="500.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="par_Ti" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="PI integral time (0 = no integral action)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="par_ff" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="model-based feed-forward of the setpoint ramp and losses">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="par_T_out_offset" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="T2 gradient offset at the OUT location">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="par_air_sensor_offset" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="T4 control-sensor calibration offset">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="par_out_sensor_offset" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="T4 OUT thermocouple offset">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="par_sensor_noise" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="sensor noise sigma per sample">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="par_dt_internal" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="maximum internal substep">
      <Real unit="s" start="0.1"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="true_T_air" valueReference="32" causality="output" variability="continuous" description="air temperature">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="true_T_wall" valueReference="33" causality="output" variability="continuous" description="wall temperature">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="true_T_out" valueReference="34" causality="output" variability="continuous" description="OUT temperature (node d plus T2 offset)">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="meas_T_air" valueReference="35" causality="output" variability="continuous" description="control-sensor reading">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="meas_T_out" valueReference="36" causality="output" variability="continuous" description="OUT thermocouple reading">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="meas_T_set" valueReference="37" causality="output" variability="continuous" description="active (ramping) setpoint">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="true_P_heat" valueReference="38" causality="output" variability="continuous" description="heater power">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="true_P_cool" valueReference="39" causality="output" variability="continuous" description="cooling power">
      <Real unit="W"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="sts_heater_duty" valueReference="40" causality="output" variability="continuous" description="heater duty 0..1">
      <Real/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="sts_ramp_done" valueReference="41" causality="output" variability="discrete" description="active setpoint has reached the target">
      <Boolean/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="sts_compressor_on" valueReference="42" causality="output" variability="discrete" description="refrigeration running">
      <Boolean/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="sts_stage" valueReference="43" causality="output" variability="discrete" description="0 = heat_only, 1 = single_stage, 2 = cascade">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
