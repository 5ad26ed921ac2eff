<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="accel_single_axis" guid="{8f0c6a52-4a55-4c3e-9a51-0a7d1e2b6c03}"
  description="Single-axis accelerometer (10-accelerometers Part 1)"
  generationTool="inertest" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="accel_single_axis" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false" canInterpolateInputs="false"
    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1/(m/s2)"><BaseUnit m="-1" s="2"/></Unit>
    <Unit name="1/K"><BaseUnit K="-1"/></Unit>
    <Unit name="1/T"><BaseUnit kg="-1" s="2" A="1"/></Unit>
    <Unit name="1/V"><BaseUnit kg="-1" m="-2" s="3" A="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="K"><BaseUnit K="1"/></Unit>
    <Unit name="T"><BaseUnit kg="1" s="-2" A="-1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="V/(m/s2)"><BaseUnit kg="1" m="1" s="-1" A="-1"/></Unit>
    <Unit name="V/K"><BaseUnit kg="1" m="2" s="-3" A="-1" K="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError"/>
    <Category name="logEvents"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.01"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="f_ref_b_x" valueReference="0" causality="input" variability="continuous" description="specific force at the body reference point, x">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="f_ref_b_y" valueReference="1" causality="input" variability="continuous" description="specific force at the body reference point, y">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="f_ref_b_z" valueReference="2" causality="input" variability="continuous" description="specific force at the body reference point, z">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="omega_b_x" valueReference="3" causality="input" variability="continuous" description="body angular rate, x">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="omega_b_y" valueReference="4" causality="input" variability="continuous" description="body angular rate, y">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="omega_b_z" valueReference="5" causality="input" variability="continuous" description="body angular rate, z">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="omega_dot_b_x" valueReference="6" causality="input" variability="continuous" description="body angular acceleration, x">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="omega_dot_b_y" valueReference="7" causality="input" variability="continuous" description="body angular acceleration, y">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="omega_dot_b_z" valueReference="8" causality="input" variability="continuous" description="body angular acceleration, z">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="B_b_x" valueReference="9" causality="input" variability="continuous" description="magnetic field in body axes, x">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="B_b_y" valueReference="10" causality="input" variability="continuous" description="magnetic field in body axes, y">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="B_b_z" valueReference="11" causality="input" variability="continuous" description="magnetic field in body axes, z">
      <Real unit="T" start="0.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="a_extra_b_x" valueReference="12" causality="input" variability="continuous" description="extra equivalent acceleration (acoustic), x">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="a_extra_b_y" valueReference="13" causality="input" variability="continuous" description="extra equivalent acceleration (acoustic), y">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="a_extra_b_z" valueReference="14" causality="input" variability="continuous" description="extra equivalent acceleration (acoustic), z">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="T_case" valueReference="15" causality="input" variability="continuous" description="case / chamber temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="V_supply" valueReference="16" causality="input" variability="continuous" description="supply voltage (&lt;= 0: V_nom)">
      <Real unit="V" start="0.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="power_on" valueReference="17" causality="input" variability="discrete" description="off: u = 0; each rising edge draws a new turn-on bias">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="ia_b_x" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="nominal IA unit vector, x">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="ia_b_y" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="nominal IA unit vector, y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="ia_b_z" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="nominal IA unit vector, z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="pa_b_x" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="nominal PA unit vector, x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="pa_b_y" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="nominal PA unit vector, y">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="pa_b_z" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="nominal PA unit vector, z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="oa_b_x" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="nominal OA unit vector, x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="oa_b_y" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="nominal OA unit vector, y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="oa_b_z" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="nominal OA unit vector, z">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="lever_arm_b_x" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="proof-mass position, x">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="lever_arm_b_y" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="proof-mass position, y">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="lever_arm_b_z" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="proof-mass position, z">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="K0" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="bias">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="k1" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="scale factor (V, Hz or counts per m/s2)">
      <Real unit="V/(m/s2)" start="0.1"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="K2" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="second-order nonlinearity">
      <Real unit="1/(m/s2)" start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="K3" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="third-order nonlinearity, (m/s2)^-2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="K4" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="fourth-order nonlinearity, (m/s2)^-3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="delta_o" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="IA misalignment toward PA (about OA)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="delta_p" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="IA misalignment away from OA (about PA)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="K_ip" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="cross-axis product IA*PA (vibropendulous)">
      <Real unit="1/(m/s2)" start="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="K_io" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="cross-axis product IA*OA">
      <Real unit="1/(m/s2)" start="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="K_po" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="cross-axis product PA*OA">
      <Real unit="1/(m/s2)" start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="K_pp" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="cross-axis square PA^2">
      <Real unit="1/(m/s2)" start="0.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="K_oo" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="cross-axis square OA^2">
      <Real unit="1/(m/s2)" start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="f0" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="natural frequency">
      <Real unit="Hz" start="300.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="xi" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="damping ratio">
      <Real start="0.7"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="dyn_model" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="0 = none (q = d), 1 = second order (exact ZOH)">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="nl_placement" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="0 = before dynamics, 1 = after dynamics">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="ang_acc_sens" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="m/s2 per rad/s2 about OA">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="anisoinertia" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="m/s2 per (rad/s)^2, times w_i*w_p">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="T_H" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="nominal temperature">
      <Real unit="K" start="298.15"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="bias_tempco" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="bias temperature coefficient c1">
      <Real unit="V/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="bias_tempco_2" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="bias cubic-model coefficient c2, V/K^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="bias_tempco_3" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="bias cubic-model coefficient c3, V/K^3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="scale_factor_tempco_rel" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="relative scale-factor temperature coefficient">
      <Real unit="1/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="scale_factor_tempco_rel_2" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="relative scale-factor coefficient, 1/K^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="scale_factor_tempco_rel_3" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="relative scale-factor coefficient, 1/K^3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="bias_tempco_below" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="piecewise bias slope below T_H">
      <Real unit="V/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="bias_tempco_above" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="piecewise bias slope above T_H">
      <Real unit="V/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="scale_factor_tempco_rel_below" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="piecewise relative SF slope below T_H">
      <Real unit="1/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="scale_factor_tempco_rel_above" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="piecewise relative SF slope above T_H">
      <Real unit="1/K" start="0.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="tau_th" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="thermal lag case -&gt; instrument (0 = none)">
      <Real unit="s" start="600.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="T_sensor_noise" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="on-board temperature sensor noise sigma">
      <Real unit="K" start="0.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="V_nom" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="nominal supply">
      <Real unit="V" start="15.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="supply_sens_bias" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="bias change per supply volt, V/V">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="supply_sens_sf_rel" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="relative SF change per supply volt">
      <Real unit="1/V" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="ratiometric" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="u0 and k1 proportional to V_supply">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="mag_sens_bias_x" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="bias shift per tesla of B_x, m/s2 per T">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="mag_sens_bias_y" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="bias shift per tesla of B_y, m/s2 per T">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="mag_sens_bias_z" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="bias shift per tesla of B_z, m/s2 per T">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="mag_sens_sf_x" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="relative SF change per tesla of B_x">
      <Real unit="1/T" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="mag_sens_sf_y" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="relative SF change per tesla of B_y">
      <Real unit="1/T" start="0.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="mag_sens_sf_z" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="relative SF change per tesla of B_z">
      <Real unit="1/T" start="0.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="mag_sens_bias_quad" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="bias per |B|^2, m/s2 per T^2">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="allan_N" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="white acceleration noise, (m/s2)/sqrt(Hz)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="allan_B" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="bias instability (flicker, Allan floor 0.6643 B over [allan_B_tau_min, allan_B_tau_max])">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="allan_tau_B" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="single-GM bias instability (used when allan_B_tau_max not above 0): tau of its Allan peak">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="allan_K" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="acceleration random walk, (m/s2)/sqrt(s)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="allan_R" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="acceleration ramp, m/s3">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="allan_Q" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="velocity quantisation Q (white error of quantum sqrt(12) Q on the integrated output; delta_v_pulses: the pulse quantum)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="sigma_on" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="turn-on bias sigma">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="noise_placement" valueReference="79" causality="parameter" variability="fixed" initial="exact" description="0 = after dynamics, 1 = before dynamics">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="rng_seed" valueReference="80" causality="parameter" variability="fixed" initial="exact" description="initial state of the random generator">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="range" valueReference="81" causality="parameter" variability="fixed" initial="exact" description="input range, clip of q + n (0 = none)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="u_min" valueReference="82" causality="parameter" variability="fixed" initial="exact" description="lower output rail (u_max &lt;= u_min: none)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="u_max" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="upper output rail">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="adc_lsb" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="output quantisation step (0 = none)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="output_kind" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="0 = voltage, 1 = frequency, 2 = counts, 3 = delta_v_pulses">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="fs" valueReference="86" causality="parameter" variability="fixed" initial="exact" description="output sample rate (the rig steps the FMU at 1/fs)">
      <Real unit="Hz" start="100.0"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="pa_toward_mass" valueReference="87" causality="parameter" variability="fixed" initial="exact" description="PA sign declaration (coefficients refer to the declared PA)">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="damage_level" valueReference="88" causality="parameter" variability="fixed" initial="exact" description="|f_i| above which the damage shifts apply (0 = off)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="damage_shift_bias" valueReference="89" causality="parameter" variability="fixed" initial="exact" description="permanent bias shift after damage">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="damage_shift_sf_rel" valueReference="90" causality="parameter" variability="fixed" initial="exact" description="permanent relative SF shift after damage">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="u" valueReference="91" causality="output" variability="continuous" description="output (V, Hz or counts)">
      <Real/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="T_sensor" valueReference="92" causality="output" variability="continuous" description="on-board temperature sensor">
      <Real unit="K"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="saturated" valueReference="93" causality="output" variability="discrete" description="range or rail clipping active">
      <Boolean/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="q_ind" valueReference="94" causality="output" variability="continuous" description="indicated acceleration before noise">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="allan_B_tau_min" valueReference="95" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: start of the flat Allan floor (allan_B_tau_max not above 0: one Gauss-Markov process peaking at allan_tau_B)">
      <Real unit="s" start="0.01"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="allan_B_tau_max" valueReference="96" causality="parameter" variability="fixed" initial="exact" description="flicker bias instability: end of the flat Allan floor">
      <Real unit="s" start="100000.0"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="vib_kind" valueReference="97" causality="input" variability="discrete" description="shaker excitation: 0 off, 1 sine or log sweep, 2 random, 3 half-sine, 4 terminal-peak sawtooth, 5 trapezoid shock">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="vib_t0" valueReference="98" causality="input" variability="continuous" description="start time of the excitation (phase zero, sweep start, pulse start)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="vib_freq" valueReference="99" causality="input" variability="continuous" description="dwell frequency or log-sweep start frequency">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="vib_sweep_k" valueReference="100" causality="input" variability="continuous" description="log sweep rate k: f = vib_freq exp(k (t - vib_t0)); 0 for a dwell">
      <Real unit="1/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="vib_amp" valueReference="101" causality="input" variability="continuous" description="true table acceleration at the control point: peak (sine, shock) or rms (random)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="vib_dir_b_x" valueReference="102" causality="input" variability="continuous" description="shaker axis in body axes, x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="vib_dir_b_y" valueReference="103" causality="input" variability="continuous" description="shaker axis in body axes, y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="vib_dir_b_z" valueReference="104" causality="input" variability="continuous" description="shaker axis in body axes, z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="vib_cross_b_x" valueReference="105" causality="input" variability="continuous" description="in-phase transverse acceleration per unit axial, body axes, x">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="vib_cross_b_y" valueReference="106" causality="input" variability="continuous" description="in-phase transverse acceleration per unit axial, body axes, y">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="vib_cross_b_z" valueReference="107" causality="input" variability="continuous" description="in-phase transverse acceleration per unit axial, body axes, z">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="vib_fix_fn" valueReference="108" causality="input" variability="continuous" description="fixture resonance between table and DUT (0: rigid)">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="vib_fix_q" valueReference="109" causality="input" variability="continuous" description="fixture resonance quality factor">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="vib_ctrl_gain" valueReference="110" causality="input" variability="continuous" description="control channel: measured over true level">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="vib_ctrl_phase" valueReference="111" causality="input" variability="continuous" description="control channel phase error">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="vib_ctrl_noise" valueReference="112" causality="input" variability="continuous" description="control channel noise density, (m/s2)/sqrt(Hz)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="vib_pulse_T" valueReference="113" causality="input" variability="continuous" description="shock pulse duration">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="vib_psd_n" valueReference="114" causality="input" variability="discrete" description="random: number of PSD breakpoints (0: flat between vib_band_lo and vib_band_hi)">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="vib_psd_f_1" valueReference="115" causality="input" variability="continuous" description="random: PSD breakpoint frequency 1">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="vib_psd_S_1" valueReference="116" causality="input" variability="continuous" description="random: one-sided PSD at breakpoint 1, (m/s2)^2/Hz (shape; scaled to vib_amp rms)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="vib_psd_f_2" valueReference="117" causality="input" variability="continuous" description="random: PSD breakpoint frequency 2">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="vib_psd_S_2" valueReference="118" causality="input" variability="continuous" description="random: one-sided PSD at breakpoint 2, (m/s2)^2/Hz (shape; scaled to vib_amp rms)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="vib_psd_f_3" valueReference="119" causality="input" variability="continuous" description="random: PSD breakpoint frequency 3">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="vib_psd_S_3" valueReference="120" causality="input" variability="continuous" description="random: one-sided PSD at breakpoint 3, (m/s2)^2/Hz (shape; scaled to vib_amp rms)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="vib_psd_f_4" valueReference="121" causality="input" variability="continuous" description="random: PSD breakpoint frequency 4">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="vib_psd_S_4" valueReference="122" causality="input" variability="continuous" description="random: one-sided PSD at breakpoint 4, (m/s2)^2/Hz (shape; scaled to vib_amp rms)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="vib_psd_f_5" valueReference="123" causality="input" variability="continuous" description="random: PSD breakpoint frequency 5">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="vib_psd_S_5" valueReference="124" causality="input" variability="continuous" description="random: one-sided PSD at breakpoint 5, (m/s2)^2/Hz (shape; scaled to vib_amp rms)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="vib_psd_f_6" valueReference="125" causality="input" variability="continuous" description="random: PSD breakpoint frequency 6">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="vib_psd_S_6" valueReference="126" causality="input" variability="continuous" description="random: one-sided PSD at breakpoint 6, (m/s2)^2/Hz (shape; scaled to vib_amp rms)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 128 -->
    <ScalarVariable name="vib_band_lo" valueReference="127" causality="input" variability="continuous" description="random: lower band edge of a flat PSD">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 129 -->
    <ScalarVariable name="vib_band_hi" valueReference="128" causality="input" variability="continuous" description="random: upper band edge of a flat PSD">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 130 -->
    <ScalarVariable name="ac_kind" valueReference="129" causality="input" variability="discrete" description="acoustic input: 0 off, 1 band noise, 2 decaying tone">
      <Integer start="0"/>
    </ScalarVariable>
    <!-- index 131 -->
    <ScalarVariable name="ac_p" valueReference="130" causality="input" variability="continuous" description="acoustic pressure P = P_min 10^(L/20) at the DUT (rms)">
      <Real unit="Pa" start="0.0"/>
    </ScalarVariable>
    <!-- index 132 -->
    <ScalarVariable name="ac_f_lo" valueReference="131" causality="input" variability="continuous" description="acoustic band lower edge">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 133 -->
    <ScalarVariable name="ac_f_hi" valueReference="132" causality="input" variability="continuous" description="acoustic band upper edge">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 134 -->
    <ScalarVariable name="ac_slope" valueReference="133" causality="input" variability="continuous" description="acoustic PSD exponent (0 white, -1 pink)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 135 -->
    <ScalarVariable name="ac_tone_f" valueReference="134" causality="input" variability="continuous" description="acoustic tone frequency">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 136 -->
    <ScalarVariable name="ac_tone_decay" valueReference="135" causality="input" variability="continuous" description="acoustic tone decay rate alpha">
      <Real unit="1/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 137 -->
    <ScalarVariable name="ac_tone_phase" valueReference="136" causality="input" variability="continuous" description="acoustic tone phase beta">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 138 -->
    <ScalarVariable name="ac_t0" valueReference="137" causality="input" variability="continuous" description="acoustic start time">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 139 -->
    <ScalarVariable name="delay" valueReference="138" causality="parameter" variability="fixed" initial="exact" description="measurement delay tau_d of the vibration response (ADC, filter, processing)">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 140 -->
    <ScalarVariable name="acoustic_area" valueReference="139" causality="parameter" variability="fixed" initial="exact" description="exposed surface S for the acoustic equivalent acceleration">
      <Real unit="m2" start="0.0"/>
    </ScalarVariable>
    <!-- index 141 -->
    <ScalarVariable name="acoustic_mass" valueReference="140" causality="parameter" variability="fixed" initial="exact" description="instrument mass m for the acoustic equivalent acceleration">
      <Real unit="kg" start="0.0"/>
    </ScalarVariable>
    <!-- index 142 -->
    <ScalarVariable name="acoustic_peak_factor" valueReference="141" causality="parameter" variability="fixed" initial="exact" description="tone peak = sqrt(2) S P / m instead of the textbook's S P / m">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 143 -->
    <ScalarVariable name="u_mean" valueReference="142" causality="output" variability="continuous" description="output averaged over the step (integrating channel, before clipping)">
      <Real/>
    </ScalarVariable>
    <!-- index 144 -->
    <ScalarVariable name="u_dre" valueReference="143" causality="output" variability="continuous" description="tracking-filter phasor of u at the drive frequency, real part (output units)">
      <Real/>
    </ScalarVariable>
    <!-- index 145 -->
    <ScalarVariable name="u_dim" valueReference="144" causality="output" variability="continuous" description="tracking-filter phasor of u at the drive frequency, imaginary part">
      <Real/>
    </ScalarVariable>
    <!-- index 146 -->
    <ScalarVariable name="u_ctrl_re" valueReference="145" causality="output" variability="continuous" description="control accelerometer phasor (sine) or rms (random), real part">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 147 -->
    <ScalarVariable name="u_ctrl_im" valueReference="146" causality="output" variability="continuous" description="control accelerometer phasor, imaginary part">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 148 -->
    <ScalarVariable name="u_freq" valueReference="147" causality="output" variability="continuous" description="drive frequency of the tracking filter (mean over the step)">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 149 -->
    <ScalarVariable name="u_ms" valueReference="148" causality="output" variability="continuous" description="mean square over the step of the random, shock and acoustic part of u plus the white noise (allan_N, allan_Q) the step carries: an AC rms meter (output units squared)">
      <Real/>
    </ScalarVariable>
    <!-- index 150 -->
    <ScalarVariable name="ac_nbands" valueReference="149" causality="input" variability="continuous" description="acoustic band spectrum: number of bands (0: the power law ac_f_lo, ac_f_hi, ac_slope)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 151 -->
    <ScalarVariable name="ac_band_ratio" valueReference="150" causality="input" variability="continuous" description="ratio of adjacent band centres (2 octave, 2^(1/3) third-octave); band edges at the centre over and times its square root">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 152 -->
    <ScalarVariable name="ac_band_fc_1" valueReference="151" causality="input" variability="continuous" description="centre frequency of acoustic band 1">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 153 -->
    <ScalarVariable name="ac_band_fc_2" valueReference="152" causality="input" variability="continuous" description="centre frequency of acoustic band 2">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 154 -->
    <ScalarVariable name="ac_band_fc_3" valueReference="153" causality="input" variability="continuous" description="centre frequency of acoustic band 3">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 155 -->
    <ScalarVariable name="ac_band_fc_4" valueReference="154" causality="input" variability="continuous" description="centre frequency of acoustic band 4">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 156 -->
    <ScalarVariable name="ac_band_fc_5" valueReference="155" causality="input" variability="continuous" description="centre frequency of acoustic band 5">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 157 -->
    <ScalarVariable name="ac_band_fc_6" valueReference="156" causality="input" variability="continuous" description="centre frequency of acoustic band 6">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 158 -->
    <ScalarVariable name="ac_band_fc_7" valueReference="157" causality="input" variability="continuous" description="centre frequency of acoustic band 7">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 159 -->
    <ScalarVariable name="ac_band_fc_8" valueReference="158" causality="input" variability="continuous" description="centre frequency of acoustic band 8">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 160 -->
    <ScalarVariable name="ac_band_fc_9" valueReference="159" causality="input" variability="continuous" description="centre frequency of acoustic band 9">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 161 -->
    <ScalarVariable name="ac_band_fc_10" valueReference="160" causality="input" variability="continuous" description="centre frequency of acoustic band 10">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 162 -->
    <ScalarVariable name="ac_band_fc_11" valueReference="161" causality="input" variability="continuous" description="centre frequency of acoustic band 11">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 163 -->
    <ScalarVariable name="ac_band_fc_12" valueReference="162" causality="input" variability="continuous" description="centre frequency of acoustic band 12">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 164 -->
    <ScalarVariable name="ac_band_fc_13" valueReference="163" causality="input" variability="continuous" description="centre frequency of acoustic band 13">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 165 -->
    <ScalarVariable name="ac_band_fc_14" valueReference="164" causality="input" variability="continuous" description="centre frequency of acoustic band 14">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 166 -->
    <ScalarVariable name="ac_band_fc_15" valueReference="165" causality="input" variability="continuous" description="centre frequency of acoustic band 15">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 167 -->
    <ScalarVariable name="ac_band_fc_16" valueReference="166" causality="input" variability="continuous" description="centre frequency of acoustic band 16">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 168 -->
    <ScalarVariable name="ac_band_fc_17" valueReference="167" causality="input" variability="continuous" description="centre frequency of acoustic band 17">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 169 -->
    <ScalarVariable name="ac_band_fc_18" valueReference="168" causality="input" variability="continuous" description="centre frequency of acoustic band 18">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 170 -->
    <ScalarVariable name="ac_band_fc_19" valueReference="169" causality="input" variability="continuous" description="centre frequency of acoustic band 19">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 171 -->
    <ScalarVariable name="ac_band_fc_20" valueReference="170" causality="input" variability="continuous" description="centre frequency of acoustic band 20">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 172 -->
    <ScalarVariable name="ac_band_fc_21" valueReference="171" causality="input" variability="continuous" description="centre frequency of acoustic band 21">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 173 -->
    <ScalarVariable name="ac_band_fc_22" valueReference="172" causality="input" variability="continuous" description="centre frequency of acoustic band 22">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 174 -->
    <ScalarVariable name="ac_band_fc_23" valueReference="173" causality="input" variability="continuous" description="centre frequency of acoustic band 23">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 175 -->
    <ScalarVariable name="ac_band_fc_24" valueReference="174" causality="input" variability="continuous" description="centre frequency of acoustic band 24">
      <Real unit="Hz" start="0.0"/>
    </ScalarVariable>
    <!-- index 176 -->
    <ScalarVariable name="ac_band_S_1" valueReference="175" causality="input" variability="continuous" description="pressure PSD of acoustic band 1, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 177 -->
    <ScalarVariable name="ac_band_S_2" valueReference="176" causality="input" variability="continuous" description="pressure PSD of acoustic band 2, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 178 -->
    <ScalarVariable name="ac_band_S_3" valueReference="177" causality="input" variability="continuous" description="pressure PSD of acoustic band 3, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 179 -->
    <ScalarVariable name="ac_band_S_4" valueReference="178" causality="input" variability="continuous" description="pressure PSD of acoustic band 4, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 180 -->
    <ScalarVariable name="ac_band_S_5" valueReference="179" causality="input" variability="continuous" description="pressure PSD of acoustic band 5, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 181 -->
    <ScalarVariable name="ac_band_S_6" valueReference="180" causality="input" variability="continuous" description="pressure PSD of acoustic band 6, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 182 -->
    <ScalarVariable name="ac_band_S_7" valueReference="181" causality="input" variability="continuous" description="pressure PSD of acoustic band 7, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 183 -->
    <ScalarVariable name="ac_band_S_8" valueReference="182" causality="input" variability="continuous" description="pressure PSD of acoustic band 8, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 184 -->
    <ScalarVariable name="ac_band_S_9" valueReference="183" causality="input" variability="continuous" description="pressure PSD of acoustic band 9, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 185 -->
    <ScalarVariable name="ac_band_S_10" valueReference="184" causality="input" variability="continuous" description="pressure PSD of acoustic band 10, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 186 -->
    <ScalarVariable name="ac_band_S_11" valueReference="185" causality="input" variability="continuous" description="pressure PSD of acoustic band 11, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 187 -->
    <ScalarVariable name="ac_band_S_12" valueReference="186" causality="input" variability="continuous" description="pressure PSD of acoustic band 12, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 188 -->
    <ScalarVariable name="ac_band_S_13" valueReference="187" causality="input" variability="continuous" description="pressure PSD of acoustic band 13, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 189 -->
    <ScalarVariable name="ac_band_S_14" valueReference="188" causality="input" variability="continuous" description="pressure PSD of acoustic band 14, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 190 -->
    <ScalarVariable name="ac_band_S_15" valueReference="189" causality="input" variability="continuous" description="pressure PSD of acoustic band 15, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 191 -->
    <ScalarVariable name="ac_band_S_16" valueReference="190" causality="input" variability="continuous" description="pressure PSD of acoustic band 16, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 192 -->
    <ScalarVariable name="ac_band_S_17" valueReference="191" causality="input" variability="continuous" description="pressure PSD of acoustic band 17, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 193 -->
    <ScalarVariable name="ac_band_S_18" valueReference="192" causality="input" variability="continuous" description="pressure PSD of acoustic band 18, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 194 -->
    <ScalarVariable name="ac_band_S_19" valueReference="193" causality="input" variability="continuous" description="pressure PSD of acoustic band 19, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 195 -->
    <ScalarVariable name="ac_band_S_20" valueReference="194" causality="input" variability="continuous" description="pressure PSD of acoustic band 20, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 196 -->
    <ScalarVariable name="ac_band_S_21" valueReference="195" causality="input" variability="continuous" description="pressure PSD of acoustic band 21, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 197 -->
    <ScalarVariable name="ac_band_S_22" valueReference="196" causality="input" variability="continuous" description="pressure PSD of acoustic band 22, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 198 -->
    <ScalarVariable name="ac_band_S_23" valueReference="197" causality="input" variability="continuous" description="pressure PSD of acoustic band 23, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 199 -->
    <ScalarVariable name="ac_band_S_24" valueReference="198" causality="input" variability="continuous" description="pressure PSD of acoustic band 24, relative, constant across the band (1/Hz: its share of the overall ac_p^2 per hertz; only the shape is used)">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 200 -->
    <ScalarVariable name="vib_f_end" valueReference="199" causality="input" variability="discrete" description="end frequency of the log sweep, where it holds (0: none)">
      <Real start="0.0" unit="Hz"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
