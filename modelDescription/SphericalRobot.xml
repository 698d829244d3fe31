<?xml version="1.0" encoding="UTF-8"?>
<!--
  SphericalRobot: the attitude dynamics of the spherical underwater exploring robot BYSQ-2,
  Liu, "Hierarchical sliding mode attitude control of a spherical underwater exploring robot",
  Mathematical Models in Engineering, 2020, eq. (28).

  This file is the single source of truth for the FMU's interface: build.rs reads it and generates
  the typed value-reference constants the model code uses, and `cargo xtask dist` ships it as the
  FMU's modelDescription.xml. Value references are dense (0..N-1) and unique across types.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SphericalRobot"
  guid="{5b0f3a54-8c1e-4f0e-9d7a-2f6b1c9e4a03}"
  description="Attitude dynamics of a spherical underwater exploring robot, eq. (28) of Liu (2020)"
  author="spherical-hsmc contributors"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hand-written (spherical-hsmc)"
  variableNamingConvention="flat"
  numberOfEventIndicators="1">

  <!-- Model Exchange: the master integrates eq. (28)'s z1..z8 (phi, theta, psi, p, q, r,
       omega_sleeve, alpha) with its own solver; the one event indicator, cos(theta)^2 - 1e-6,
       (euler_margin) crosses zero 1 mrad before the Euler singularity theta = +-pi/2, where the simulation is
       terminated with a message (Co-Simulation integrates a quaternion and goes on). -->
  <ModelExchange
    modelIdentifier="SphericalRobot"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <CoSimulation
    modelIdentifier="SphericalRobot"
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
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="1/(kg.m2)"><BaseUnit kg="-1" m="-2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Model events: singular attitudes, substep limits"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (always reported)"/>
    <Category name="logAll" description="Every call into the FMU"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.001" tolerance="1e-6"/>

  <!-- Which variables are the event indicators (FMI 2.0 counts them, FMI 3.0 names them; the
       FMI 3.0 modelDescription is generated from this file). -->
  <VendorAnnotations>
    <Tool name="spherical-hsmc"><EventIndicators><Variable name="euler_margin"/></EventIndicators></Tool>
  </VendorAnnotations>

  <ModelVariables>
    <!-- Inputs, held over a communication step -->
    <ScalarVariable name="tau1" valueReference="0" causality="input" variability="continuous"
      description="Long-axis motor torque tau1 = M1, eq. (27)">
      <Real unit="N.m" start="0"/></ScalarVariable>
    <ScalarVariable name="tau2" valueReference="1" causality="input" variability="continuous"
      description="Short-axis motor torque tau2 = M2, eq. (27)">
      <Real unit="N.m" start="0"/></ScalarVariable>
    <ScalarVariable name="d1" valueReference="2" causality="input" variability="continuous"
      description="Disturbance acceleration added to phi'', eq. (31)">
      <Real unit="rad/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="d2" valueReference="3" causality="input" variability="continuous"
      description="Disturbance acceleration added to theta'', eq. (31)">
      <Real unit="rad/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="d3" valueReference="4" causality="input" variability="continuous"
      description="Disturbance acceleration added to psi'', eq. (31)">
      <Real unit="rad/s2" start="0"/></ScalarVariable>

    <!-- Outputs: the states z1..z8 of eq. (28) and the Euler rates of eq. (5) -->
    <ScalarVariable name="phi" valueReference="5" causality="output" variability="continuous" initial="calculated"
      description="Roll angle z1 (continuous, not wrapped)">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="theta" valueReference="6" causality="output" variability="continuous" initial="calculated"
      description="Pitch angle z2">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="psi" valueReference="7" causality="output" variability="continuous" initial="calculated"
      description="Yaw angle z3 (continuous, not wrapped)">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="p" valueReference="8" causality="output" variability="continuous" initial="calculated"
      description="Body rate about the long axis x1, z4">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="9" causality="output" variability="continuous" initial="calculated"
      description="Body rate about y1, z5">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="10" causality="output" variability="continuous" initial="calculated"
      description="Body rate about z1, z6">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="omega_sleeve" valueReference="11" causality="output" variability="continuous" initial="calculated"
      description="Sleeve rate z7 of eq. (7)">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="alpha" valueReference="12" causality="output" variability="continuous" initial="calculated"
      description="Sleeve angle alpha = z8 relative to the shell, eq. (8)">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="phi_dot" valueReference="13" causality="output" variability="continuous" initial="calculated"
      description="Roll rate, eq. (5)">
      <Real unit="rad/s" derivative="6"/></ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="14" causality="output" variability="continuous" initial="calculated"
      description="Pitch rate, eq. (5)">
      <Real unit="rad/s" derivative="7"/></ScalarVariable>
    <ScalarVariable name="psi_dot" valueReference="15" causality="output" variability="continuous" initial="calculated"
      description="Yaw rate, eq. (5)">
      <Real unit="rad/s" derivative="8"/></ScalarVariable>

    <!-- Inertias: ESTIMATES, not from the paper (which gives none); shared/notes/findings.md,
         a 0.4 m neutrally buoyant sphere. I1z = I1y by eqs. (15), (20); I2z = I2y by eq. (17). -->
    <ScalarVariable name="I1x" valueReference="16" causality="parameter" variability="fixed" initial="exact"
      description="Shell inertia about x1 (estimate: thin shell 2/3 m R^2, 10.1 kg, R = 0.2 m)">
      <Real unit="kg.m2" start="0.27" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="I1y" valueReference="17" causality="parameter" variability="fixed" initial="exact"
      description="Shell inertia about y1 = z1 (estimate, as I1x)">
      <Real unit="kg.m2" start="0.27" min="1e-9"/></ScalarVariable>
    <ScalarVariable name="I2x" valueReference="18" causality="parameter" variability="fixed" initial="exact"
      description="Sleeve inertia about x2 (estimate)">
      <Real unit="kg.m2" start="0.03" min="0"/></ScalarVariable>
    <ScalarVariable name="I2y" valueReference="19" causality="parameter" variability="fixed" initial="exact"
      description="Sleeve inertia about y2 = z2 (estimate)">
      <Real unit="kg.m2" start="0.105" min="0"/></ScalarVariable>
    <ScalarVariable name="I3x" valueReference="20" causality="parameter" variability="fixed" initial="exact"
      description="Pendulum inertia about x3 (estimate); I2x + I3x must be positive">
      <Real unit="kg.m2" start="0.17" min="0"/></ScalarVariable>

    <!-- Initial states: the paper's start, Section 6 -->
    <ScalarVariable name="phi0" valueReference="21" causality="parameter" variability="fixed" initial="exact"
      description="Initial roll (paper: pi/2)">
      <Real unit="rad" start="1.5707963267948966"/></ScalarVariable>
    <ScalarVariable name="theta0" valueReference="22" causality="parameter" variability="fixed" initial="exact"
      description="Initial pitch (paper: pi/4); |theta0| &lt; pi/2">
      <Real unit="rad" start="0.7853981633974483" min="-1.5707963267" max="1.5707963267"/></ScalarVariable>
    <ScalarVariable name="psi0" valueReference="23" causality="parameter" variability="fixed" initial="exact"
      description="Initial yaw (paper: pi/4)">
      <Real unit="rad" start="0.7853981633974483"/></ScalarVariable>
    <ScalarVariable name="p0" valueReference="24" causality="parameter" variability="fixed" initial="exact"
      description="Initial body rate p">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="q0" valueReference="25" causality="parameter" variability="fixed" initial="exact"
      description="Initial body rate q">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="r0" valueReference="26" causality="parameter" variability="fixed" initial="exact"
      description="Initial body rate r">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="omega_sleeve0" valueReference="27" causality="parameter" variability="fixed" initial="exact"
      description="Initial sleeve rate z7">
      <Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="alpha0" valueReference="28" causality="parameter" variability="fixed" initial="exact"
      description="Initial sleeve angle z8">
      <Real unit="rad" start="0"/></ScalarVariable>

    <!-- Calculated parameters, eq. (26) -->
    <ScalarVariable name="k1" valueReference="29" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="k1 = 1/I1x, eq. (26)">
      <Real unit="1/(kg.m2)"/></ScalarVariable>
    <ScalarVariable name="k2" valueReference="30" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="k2 = k3 = 1/(I1y + I2y), eq. (26)">
      <Real unit="1/(kg.m2)"/></ScalarVariable>
    <ScalarVariable name="k4" valueReference="31" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="k4 = 1/(I2x + I3x), eq. (26)">
      <Real unit="1/(kg.m2)"/></ScalarVariable>

    <ScalarVariable name="sleeve_model" valueReference="32" causality="parameter" variability="fixed" initial="exact"
      description="Sleeve equation: 0 = published eq. (28), z7' = -2 k4 tau1; 1 = torque balance, alpha'' = -(k1 + k4) tau1">
      <Integer start="0" min="0" max="1"/></ScalarVariable>

    <!-- The derivatives of z4..z8 of eq. (28) (z1'..z3' are phi_dot, theta_dot, psi_dot), for
         Model Exchange; Co-Simulation computes them too, from the state and the inputs. -->
    <ScalarVariable name="der_p" valueReference="33" causality="local" variability="continuous" initial="calculated"
      description="z4' = k1 tau1 + w1, eq. (28) with the disturbances of eq. (31)">
      <Real unit="rad/s2" derivative="9"/></ScalarVariable>
    <ScalarVariable name="der_q" valueReference="34" causality="local" variability="continuous" initial="calculated"
      description="z5' = k2 tau2 cos z8 + w2, eq. (28)">
      <Real unit="rad/s2" derivative="10"/></ScalarVariable>
    <ScalarVariable name="der_r" valueReference="35" causality="local" variability="continuous" initial="calculated"
      description="z6' = k3 tau2 sin z8 + w3, eq. (28)">
      <Real unit="rad/s2" derivative="11"/></ScalarVariable>
    <ScalarVariable name="der_omega_sleeve" valueReference="36" causality="local" variability="continuous" initial="calculated"
      description="z7' = -2 k4 tau1, eq. (28) (or the torque balance, sleeve_model = 1)">
      <Real unit="rad/s2" derivative="12"/></ScalarVariable>
    <ScalarVariable name="der_alpha" valueReference="37" causality="local" variability="continuous" initial="calculated"
      description="z8' = z4 + z7, eq. (28)">
      <Real unit="rad/s" derivative="13"/></ScalarVariable>

    <ScalarVariable name="euler_margin" valueReference="38" causality="local" variability="continuous" initial="calculated"
      description="cos(theta)^2 - 1e-6: Model Exchange's event indicator, zero 1 mrad before the Euler singularity theta = +-pi/2">
      <Real/></ScalarVariable>
    <!-- The independent variable (FMI 3.0 requires one; the same value references in both). -->
    <ScalarVariable name="time" valueReference="39" causality="independent" variability="continuous"
      description="Simulation time">
      <Real unit="s"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Indices (1-based): inputs tau1 1, tau2 2, d1 3, d2 4, d3 5; states phi 6, theta 7, psi 8,
         p 9, q 10, r 11, omega_sleeve 12, alpha 13. The outputs depend on the states only (no
         direct feedthrough from the torques). -->
    <Outputs>
      <Unknown index="6" dependencies="6"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="10"/>
      <Unknown index="11" dependencies="11"/>
      <Unknown index="12" dependencies="12"/>
      <Unknown index="13" dependencies="13"/>
      <Unknown index="14" dependencies="6 7 9 10 11"/>
      <Unknown index="15" dependencies="6 10 11"/>
      <Unknown index="16" dependencies="6 7 10 11"/>
    </Outputs>
    <!-- The order of the derivatives is the order of the state vector: z1..z8 of eq. (28). -->
    <Derivatives>
      <Unknown index="14" dependencies="6 7 9 10 11"/>
      <Unknown index="15" dependencies="6 10 11"/>
      <Unknown index="16" dependencies="6 7 10 11"/>
      <Unknown index="34" dependencies="1 3 5 7"/>
      <Unknown index="35" dependencies="2 4 5 6 7 13"/>
      <Unknown index="36" dependencies="2 4 5 6 7 13"/>
      <Unknown index="37" dependencies="1"/>
      <Unknown index="38" dependencies="9 12"/>
    </Derivatives>
    <!-- At initialization the outputs are the start parameters and eq. (5) of them, never the
         inputs (no algebraic loop through the plant); k1, k2, k4 are eq. (26) of the inertias; the
         derivatives also depend on the inputs, as eq. (28) does. Indices: I1x 17, I1y 18, I2x 19,
         I2y 20, I3x 21, phi0 22, theta0 23, psi0 24, p0 25, q0 26, r0 27, omega_sleeve0 28,
         alpha0 29, sleeve_model 33. -->
    <InitialUnknowns>
      <Unknown index="6" dependencies="22"/>
      <Unknown index="7" dependencies="23"/>
      <Unknown index="8" dependencies="24"/>
      <Unknown index="9" dependencies="25"/>
      <Unknown index="10" dependencies="26"/>
      <Unknown index="11" dependencies="27"/>
      <Unknown index="12" dependencies="28"/>
      <Unknown index="13" dependencies="29"/>
      <Unknown index="14" dependencies="22 23 25 26 27"/>
      <Unknown index="15" dependencies="22 26 27"/>
      <Unknown index="16" dependencies="22 23 26 27"/>
      <Unknown index="30" dependencies="17"/>
      <Unknown index="31" dependencies="18 20"/>
      <Unknown index="32" dependencies="19 21"/>
      <Unknown index="34" dependencies="1 3 5 17 23"/>
      <Unknown index="35" dependencies="2 4 5 18 20 22 23 29"/>
      <Unknown index="36" dependencies="2 4 5 18 20 22 23 29"/>
      <Unknown index="37" dependencies="1 17 19 21 33"/>
      <Unknown index="38" dependencies="25 28"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
