<?xml version="1.0" encoding="UTF-8"?>
<!--
  HsmcController: the hierarchical sliding-mode attitude law of Liu (2020), eqs. (50) and (57),
  and variants selected by the parameter "law".

  This file is the single source of truth for the FMU's interface: build.rs reads it and generates
  the typed value-reference constants the model code uses, and `cargo xtask dist` ships it as the
  FMU's modelDescription.xml. Value references are dense (0..N-1) and unique across types.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="HsmcController"
  guid="{e6d7c791-854c-4e8a-a010-48b5f28cb29e}"
  description="Hierarchical sliding-mode attitude controller, eqs. (50) and (57) of Liu (2020)"
  author="spherical-hsmc contributors"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hand-written (spherical-hsmc)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="HsmcController"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="1/(kg.m2)"><BaseUnit kg="-1" m="-2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Model events: singular denominators, saturation"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (always reported)"/>
    <Category name="logAll" description="Every call into the FMU"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001" tolerance="1e-6"/>

  <ModelVariables>
    <ScalarVariable name="phi" valueReference="0" causality="input" variability="continuous"
      description="Roll angle of the plant">
      <Real unit="rad" start="1.5707963267948966"/></ScalarVariable>
    <ScalarVariable name="theta" valueReference="1" causality="input" variability="continuous"
      description="Pitch angle">
      <Real unit="rad" start="0.7853981633974483"/></ScalarVariable>
    <ScalarVariable name="psi" valueReference="2" causality="input" variability="continuous"
      description="Yaw angle">
      <Real unit="rad" start="0.7853981633974483"/></ScalarVariable>
    <ScalarVariable name="p" valueReference="3" causality="input" variability="continuous"
      description="Body rate p">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="4" causality="input" variability="continuous"
      description="Body rate q">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="5" causality="input" variability="continuous"
      description="Body rate r">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="alpha" valueReference="6" causality="input" variability="continuous"
      description="Sleeve angle alpha = z8, enters F1, F2, F3 of eq. (31)">
      <Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="phi_ref" valueReference="7" causality="input" variability="continuous"
      description="Roll reference phi_d (paper: pi/6)">
      <Real unit="rad" start="0.5235987755982988"/></ScalarVariable>
    <ScalarVariable name="theta_ref" valueReference="8" causality="input" variability="continuous"
      description="Pitch reference theta_d (paper: pi/3)">
      <Real unit="rad" start="1.0471975511965976"/></ScalarVariable>
    <ScalarVariable name="psi_ref" valueReference="9" causality="input" variability="continuous"
      description="Yaw reference psi_d (paper: pi/2)">
      <Real unit="rad" start="1.5707963267948966"/></ScalarVariable>
    <ScalarVariable name="tau1" valueReference="10" causality="output" variability="continuous" initial="calculated"
      description="Long-axis torque, eq. (57)">
      <Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tau2" valueReference="11" causality="output" variability="continuous" initial="calculated"
      description="Short-axis torque, eq. (50)">
      <Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="s1" valueReference="12" causality="output" variability="continuous" initial="calculated"
      description="Sliding variable s1 = c1 e1 + e1', eq. (52); law 2: the surface of the active phase (L7)">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="s2" valueReference="13" causality="output" variability="continuous" initial="calculated"
      description="Sliding variable s2 = c2 e2 + e2', eq. (35); law 2: tilt surface Sy (L9)">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="s3" valueReference="14" causality="output" variability="continuous" initial="calculated"
      description="Sliding variable s3 = c3 e3 + e3', eq. (35); law 2: tilt surface Sz (L9)">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="S" valueReference="15" causality="output" variability="continuous" initial="calculated"
      description="Second-layer surface S = C s2 + s3, eq. (43); law 2: |(Sy, Sz)|">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="c1" valueReference="16" causality="parameter" variability="tunable" initial="exact"
      description="Surface slope c1, eq. (52); paper Section 6">
      <Real unit="1/s" start="48" min="0"/></ScalarVariable>
    <ScalarVariable name="c2" valueReference="17" causality="parameter" variability="tunable" initial="exact"
      description="Surface slope c2, eq. (35); paper Section 6">
      <Real unit="1/s" start="60" min="0"/></ScalarVariable>
    <ScalarVariable name="c3" valueReference="18" causality="parameter" variability="tunable" initial="exact"
      description="Surface slope c3, eq. (35); paper Section 6">
      <Real unit="1/s" start="80" min="0"/></ScalarVariable>
    <ScalarVariable name="C" valueReference="19" causality="parameter" variability="tunable" initial="exact"
      description="Second-layer weight C, eq. (43); paper Section 6">
      <Real unit="1" start="96" min="0"/></ScalarVariable>
    <ScalarVariable name="p1" valueReference="20" causality="parameter" variability="tunable" initial="exact"
      description="Reaching gain p1, eq. (47); paper Section 6">
      <Real unit="rad/s2" start="8" min="0"/></ScalarVariable>
    <ScalarVariable name="p2" valueReference="21" causality="parameter" variability="tunable" initial="exact"
      description="Reaching gain p2, eq. (47); paper Section 6">
      <Real unit="1/s" start="9" min="0"/></ScalarVariable>
    <ScalarVariable name="p1_prime" valueReference="22" causality="parameter" variability="tunable" initial="exact"
      description="Reaching gain p1', eq. (56); paper Section 6">
      <Real unit="rad/s2" start="7" min="0"/></ScalarVariable>
    <ScalarVariable name="p2_prime" valueReference="23" causality="parameter" variability="tunable" initial="exact"
      description="Reaching gain p2', eq. (56); paper Section 6">
      <Real unit="1/s" start="12" min="0"/></ScalarVariable>
    <ScalarVariable name="D2" valueReference="24" causality="parameter" variability="tunable" initial="exact"
      description="Bound on d2, eq. (38); paper Section 6">
      <Real unit="rad/s2" start="0.1" min="0"/></ScalarVariable>
    <ScalarVariable name="D3" valueReference="25" causality="parameter" variability="tunable" initial="exact"
      description="Bound on d3, eq. (38); paper Section 6">
      <Real unit="rad/s2" start="0.3" min="0"/></ScalarVariable>
    <ScalarVariable name="k1" valueReference="26" causality="parameter" variability="tunable" initial="exact"
      description="The law's k1 = 1/I1x, eq. (26) (default matches the plant's estimate)">
      <Real unit="1/(kg.m2)" start="3.7037037037037037" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="k2" valueReference="27" causality="parameter" variability="tunable" initial="exact"
      description="The law's k2 = 1/(I1y + I2y), eq. (26) (default matches the plant's estimate)">
      <Real unit="1/(kg.m2)" start="2.6666666666666665" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="boundary_layer" valueReference="28" causality="parameter" variability="tunable" initial="exact"
      description="0 = sgn as printed, eq. (39); &gt; 0 = sat(s / boundary_layer)">
      <Real unit="rad/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="tau1_max" valueReference="29" causality="parameter" variability="tunable" initial="exact"
      description="Saturation of |tau1| (law 2 also plans with it)">
      <Real unit="N.m" start="1e9" min="0"/></ScalarVariable>
    <ScalarVariable name="tau2_max" valueReference="30" causality="parameter" variability="tunable" initial="exact"
      description="Saturation of |tau2| (law 2 also plans with it)">
      <Real unit="N.m" start="1e9" min="0"/></ScalarVariable>
    <ScalarVariable name="law" valueReference="31" causality="parameter" variability="fixed" initial="exact"
      description="Control law: 0 = eqs. (50), (57) as printed; 1 = the same with f2 corrected (cos theta); 2 = the sequenced sliding-mode law of docs/law2.md; 3 = law 2 tracking moving references with the reference rates fed forward (src/tracking.rs, docs/arc.md)">
      <Integer start="0" min="0" max="3"/></ScalarVariable>
    <ScalarVariable name="law2_k4" valueReference="32" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: the controller's k4 = 1/(I2x + I3x), eq. (26), for its sleeve observer (L5)">
      <Real unit="1/(kg.m2)" start="5.0" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_acc_cap" valueReference="33" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: cap on the design accelerations (L8)">
      <Real unit="rad/s2" start="600" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_rho" valueReference="34" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: share of each acceleration budget in the braking surfaces (L6), (L7)">
      <Real unit="1" start="0.26" min="0.01" max="0.99"/></ScalarVariable>
    <ScalarVariable name="law2_c_tilt" valueReference="35" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: slope of the tilt surface near zero (L9)">
      <Real unit="1/s" start="50" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_c_orient" valueReference="36" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: slope of the sleeve-steering surface (L14)">
      <Real unit="1/s" start="40" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_c_roll" valueReference="37" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: slope of the roll surface (L15)">
      <Real unit="1/s" start="50" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_c_trim" valueReference="38" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: slope of the sleeve-trim surface in MOVE (L14b)">
      <Real unit="1/s" start="8.5" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_k_reach" valueReference="39" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: reaching rate inside the boundary layers (L7), (L10)">
      <Real unit="1/s" start="50" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="law2_k_hold" valueReference="40" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: tilt-rate damping during ROLL (L15b), and the tilt hold along u in HOLD (L16)">
      <Real unit="1/s" start="30" min="0"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="41" causality="output" variability="discrete" initial="calculated"
      description="Law 2 phase (L11): 0 = orient the sleeve, 1 = move (tilt), 2 = roll, 3 = hold (with the dither across u); -1 under laws 0 and 1">
      <Integer/></ScalarVariable>
    <ScalarVariable name="tilt" valueReference="42" causality="output" variability="continuous" initial="calculated"
      description="Law 2: tilt error gamma (L2), the angle between the body x axis and its target; 0 under laws 0 and 1">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="roll_error" valueReference="43" causality="output" variability="continuous" initial="calculated"
      description="Law 2: roll error chi about the body x axis (L4); 0 under laws 0 and 1">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="law2_dither_acc" valueReference="44" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: base cap on the amplitude of HOLD's across-u dither in tau2 (L18); where the identifier finds a slow push to fight, the cap grows to what it needs, up to 35 rad/s2 (L25); 0 = no dither (docs/law2.md, section 5)">
      <Real unit="rad/s2" start="12" min="0"/></ScalarVariable>
    <ScalarVariable name="law2_swing_gate" valueReference="45" causality="parameter" variability="tunable" initial="exact"
      description="Law 2: HOLD follows the forced swing across u of each disturbance component its identifier has found, up to this size (L20)-(L23); of a larger one, the share that fits; the rest is fought (L23), (L25). 0 = follow none (no identifier)">
      <Real unit="rad" start="0.008" min="0"/></ScalarVariable>
    <!-- The independent variable (FMI 3.0 requires one; the same value references in both). -->
    <ScalarVariable name="time" valueReference="46" causality="independent" variability="continuous"
      description="Simulation time">
      <Real unit="s"/></ScalarVariable>
    <ScalarVariable name="phi_ref_rate" valueReference="47" causality="input" variability="continuous"
      description="Rate of the reference phi_ref (law 3 feeds it forward; laws 0-2 ignore it)">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="theta_ref_rate" valueReference="48" causality="input" variability="continuous"
      description="Rate of the reference theta_ref (law 3 feeds it forward; laws 0-2 ignore it)">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_ref_rate" valueReference="49" causality="input" variability="continuous"
      description="Rate of the reference psi_ref (law 3 feeds it forward; laws 0-2 ignore it)">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="phi_ref_acc" valueReference="50" causality="input" variability="continuous"
      description="Second derivative of the reference phi_ref (law 3 feeds it forward; laws 0-2 ignore it)">
      <Real unit="rad/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="theta_ref_acc" valueReference="51" causality="input" variability="continuous"
      description="Second derivative of the reference theta_ref (law 3 feeds it forward; laws 0-2 ignore it)">
      <Real unit="rad/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_ref_acc" valueReference="52" causality="input" variability="continuous"
      description="Second derivative of the reference psi_ref (law 3 feeds it forward; laws 0-2 ignore it)">
      <Real unit="rad/s2" start="0"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="11" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="12" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="15" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="16" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="42" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="43" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
      <Unknown index="44" dependencies="1 2 3 4 5 6 7 8 9 10 48 49 50 51 52 53"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
