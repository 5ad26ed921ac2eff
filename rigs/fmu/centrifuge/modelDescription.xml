<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="centrifuge" guid="{f30a9c1d-131b-5feb-848a-309ee87bc1ed}"
  description="Centrifuge arm with a counter-rotating stage (01-equipment 4)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="centrifuge" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1/(rad/s)2"><BaseUnit rad="-2" s="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="cmd_mode" valueReference="0" causality="input" variability="discrete" description="0 = stop (spin down at par_rate_dot_stop), 1 = rate mode">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="cmd_rate" valueReference="1" causality="input" variability="continuous" description="commanded arm rate">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="cmd_rate_dot" valueReference="2" causality="input" variability="continuous" description="ramp rate of the spin-up; 0: par_rate_dot_max">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="cmd_stage_mode" valueReference="3" causality="input" variability="discrete" description="counter-rotating stage: 0 = locked to the arm, 1 = counter-rotate at minus the arm rate">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="par_radius" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="nominal radius of the mount (rig file)">
      <Real unit="m" start="1.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="par_radius_error" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="C3: true minus nominal effective radius">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="par_stretch" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="C4: arm stretch kappa, R = R0 (1 + kappa w^2)">
      <Real unit="1/(rad/s)2" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="par_rate_scale_error" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="C1: relative error of the rate readback">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="par_rate_noise" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="C1: white noise of the rate readback, per read">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="par_rate_dot_max" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="spin-up angular acceleration limit">
      <Real unit="rad/s2" start="1.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="par_rate_dot_stop" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="spin-down angular acceleration">
      <Real unit="rad/s2" start="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="par_rate_max" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="rate ceiling (0: none); a command above it is clipped">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="par_stable_tol" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="at_speed tolerance on the true rate">
      <Real unit="rad/s" start="1e-09"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="par_tilt" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="C5: spin-axis tilt about the lab x axis">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="par_rng_seed" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="seed of the readback noise">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="true_rate" valueReference="15" causality="output" variability="continuous" description="true arm rate">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="true_rate_dot" valueReference="16" causality="output" variability="continuous" description="true arm angular acceleration">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="true_angle" valueReference="17" causality="output" variability="continuous" description="true arm angle">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="true_radius" valueReference="18" causality="output" variability="continuous" description="true effective radius (with error and stretch)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="meas_rate" valueReference="19" causality="output" variability="continuous" description="rate readback">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="stage_rate" valueReference="20" causality="output" variability="continuous" description="rate of the counter-rotating stage relative to the arm">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="stage_angle" valueReference="21" causality="output" variability="continuous" description="angle of the stage relative to the arm">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="sts_at_speed" valueReference="22" causality="output" variability="discrete" description="rate mode and at the commanded rate">
      <Boolean/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="sts_stopped" valueReference="23" causality="output" variability="discrete" description="at rest">
      <Boolean/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="par_mount_tilt" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="C6: mount misalignment, a turn of the DUT about the stage's tangential axis (a radial axis tilts toward the spin axis; the rig applies it)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
