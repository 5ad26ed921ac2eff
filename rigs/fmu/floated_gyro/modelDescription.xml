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
    <Unit name="T"><BaseUnit kg="1" s="-2" A="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="rad/s/T"><BaseUnit rad="1" s="1" A="1" kg="-1"/></Unit>
    <Unit name="rad/s/T2"><BaseUnit rad="1" s="3" A="2" kg="-2"/></Unit>
    <Unit name="rad/s/Pa2"><BaseUnit rad="1" s="3" m="2" kg="-2"/></Unit>
    <Unit name="1/Pa2"><BaseUnit s="4" m="2" kg="-2"/></Unit>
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
    <ScalarVariable name="drift_B" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="drift noise: bias instability B (flicker bank or one Gauss-Markov process)">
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
    <!-- index 39 -->
    <ScalarVariable name="B_b_x" valueReference="38" causality="input" variability="continuous" description="magnetic field on case axis x (O)">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="B_b_y" valueReference="39" causality="input" variability="continuous" description="magnetic field on case axis y (I)">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="B_b_z" valueReference="40" causality="input" variability="continuous" description="magnetic field on case axis z (S)">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="vib_kind" valueReference="41" causality="input" variability="discrete" description="shaker excitation: 0 off, 1 sine or log sweep, 2 random (rms vib_amp), other kinds: no drift effect">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="vib_t0" valueReference="42" causality="input" variability="continuous" description="start time of the excitation (phase zero, sweep start)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="vib_freq" valueReference="43" causality="input" variability="continuous" description="dwell frequency or log-sweep start frequency">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="vib_sweep_k" valueReference="44" causality="input" variability="continuous" description="log sweep rate k: f = vib_freq exp(k (t - vib_t0)); 0 for a dwell">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="vib_amp" valueReference="45" causality="input" variability="continuous" description="table acceleration at the DUT: peak (sine) or rms (random)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="vib_dir_b_x" valueReference="46" causality="input" variability="continuous" description="shaker axis in case axes, x (O)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="vib_dir_b_y" valueReference="47" causality="input" variability="continuous" description="shaker axis in case axes, y (I)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="vib_dir_b_z" valueReference="48" causality="input" variability="continuous" description="shaker axis in case axes, z (S)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="ac_kind" valueReference="49" causality="input" variability="discrete" description="acoustic input: 0 off, otherwise on at ac_p">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="ac_p" valueReference="50" causality="input" variability="continuous" description="acoustic rms pressure at the DUT">
      <Real unit="Pa" start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="mag_s_O" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="drift per field along O [(rad/s)/T]">
      <Real unit="rad/s/T" start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="mag_s_I" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="drift per field along I [(rad/s)/T]">
      <Real unit="rad/s/T" start="0.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="mag_s_S" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="drift per field along S [(rad/s)/T]">
      <Real unit="rad/s/T" start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="mag_quad" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="drift per |B|^2 [(rad/s)/T^2] (even term)">
      <Real unit="rad/s/T2" start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="ac_c0" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="acoustic drift per p^2 [(rad/s)/Pa^2]">
      <Real unit="rad/s/Pa2" start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="ac_c1" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="acoustic scale-factor change per p^2 [1/Pa^2]">
      <Real unit="1/Pa2" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="ac_sigma" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="acoustic white noise per sample at fs per p^2 [(rad/s)/Pa^2]">
      <Real unit="rad/s/Pa2" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="res_fn_1" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="structural mode 1: natural frequency (0: none)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="res_q_1" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="structural mode 1: quality factor">
      <Real start="10.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="res_gO_1" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="mode 1: gyro rate per case acceleration along O [(rad/s)/(m/s2)]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="res_gI_1" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="mode 1: gyro rate per case acceleration along I">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="res_gS_1" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="mode 1: gyro rate per case acceleration along S">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="res_fn_2" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="structural mode 2: natural frequency (0: none)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="res_q_2" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="structural mode 2: quality factor">
      <Real start="10.0"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="res_gO_2" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="mode 2: gyro rate per case acceleration along O [(rad/s)/(m/s2)]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="res_gI_2" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="mode 2: gyro rate per case acceleration along I">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="res_gS_2" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="mode 2: gyro rate per case acceleration along S">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="res_fn_3" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="structural mode 3: natural frequency (0: none)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="res_q_3" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="structural mode 3: quality factor">
      <Real start="10.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="res_gO_3" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="mode 3: gyro rate per case acceleration along O [(rad/s)/(m/s2)]">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="res_gI_3" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="mode 3: gyro rate per case acceleration along I">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="res_gS_3" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="mode 3: gyro rate per case acceleration along S">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="dmg_dose" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="vibration dose integral a_ms dt [(m/s2)^2 s] after which the shifts apply (0: never)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="dmg_w0" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="bias shift after the dose">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="dmg_kO" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="kO shift after the dose">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="dmg_kI" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="kI shift after the dose">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="dmg_kS" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="kS shift after the dose">
      <Real unit="s3/m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="vib_re" valueReference="78" causality="output" variability="continuous" description="tracking filter at the drive frequency: in-phase (with the table acceleration) part of the rate oscillation">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="vib_im" valueReference="79" causality="output" variability="continuous" description="tracking filter: quadrature part of the rate oscillation">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="vib_dose" valueReference="80" causality="output" variability="continuous" description="accumulated vibration dose integral a_ms dt [(m/s2)^2 s]">
      <Real />
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="drift_B_tau_min" valueReference="81" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: start of the flat Allan floor (drift_B_tau_max not above 0: one Gauss-Markov process peaking at drift_tau_B)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="drift_B_tau_max" valueReference="82" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: end of the flat Allan floor">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="vib_tf_sigma" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="tracking-filter output noise per phasor component per sample at fs">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="vib_f" valueReference="84" causality="output" variability="continuous" description="drive frequency of the sine or sweep at the step end (the tracking filter's reference), 0 otherwise">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="power_on" valueReference="85" causality="input" variability="discrete" description="false: unpowered (no spin, outputs 0); the vibration dose still accrues">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="vib_f_end" valueReference="86" causality="input" variability="discrete" description="end frequency of the log sweep, where it holds (0: none)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="85"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="85"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
