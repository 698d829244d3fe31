<?xml version="1.0" encoding="UTF-8"?>
<!--
  PlanarMotion: the motion along the arc: a constant-speed kinematic model in the plane normal to the yaw axis, and the current as a yaw torque
  Part of the arc experiment (docs/arc.md): every model and value here is the project's choice,
  not the paper's (the paper gives no model for the motion along its arc of Figs. 8-11).

  This file is the single source of truth for the FMU's interface: build.rs reads it and generates
  the typed value-reference constants the model code uses, and `cargo xtask dist` ships it as the
  FMU's modelDescription.xml. Value references are dense (0..N-1) and unique across types.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="PlanarMotion"
  guid="{4bb87291-598c-4f0f-975e-e65cd65f818a}"
  description="Constant-speed planar kinematics and the current of Section 6 as a yaw torque (project model, docs/arc.md)"
  author="spherical-hsmc contributors"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hand-written (spherical-hsmc)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="PlanarMotion"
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
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="1/(kg.m2)"><BaseUnit kg="-1" m="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Model events"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error (always reported)"/>
    <Category name="logAll" description="Every call into the FMU"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="7.853981633974483" stepSize="0.001" tolerance="1e-6"/>

  <ModelVariables>
    <ScalarVariable name="psi" valueReference="0" causality="input" variability="continuous"
      description="Heading: the plant yaw, the rotation about the motion plane normal (docs/arc.md)">
      <Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="calculated"
      description="Horizontal position in the motion plane">
      <Real unit="m"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="calculated"
      description="Vertical position in the motion plane (up)">
      <Real unit="m"/></ScalarVariable>
    <ScalarVariable name="d3" valueReference="3" causality="output" variability="continuous" initial="calculated"
      description="The current torque as the disturbance of eq. (31) on psi: k_w tau_w">
      <Real unit="rad/s2"/></ScalarVariable>
    <ScalarVariable name="tau_w" valueReference="4" causality="output" variability="continuous" initial="calculated"
      description="The current torque tau_w = tau_w0 + tau_w1 sin(w_w t + phase_w) (Section 6)">
      <Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="speed" valueReference="5" causality="parameter" variability="fixed" initial="exact"
      description="Constant speed along the body x axis (project choice, docs/arc.md)">
      <Real unit="m/s" start="0.1"/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="6" causality="parameter" variability="fixed" initial="exact"
      description="Initial x (Section 6: (x, y, theta) = (0, 0.5, 0))">
      <Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="y0" valueReference="7" causality="parameter" variability="fixed" initial="exact"
      description="Initial y (Section 6)">
      <Real unit="m" start="0.5"/></ScalarVariable>
    <ScalarVariable name="tau_w0" valueReference="8" causality="parameter" variability="fixed" initial="exact"
      description="Current torque mean (Section 6)">
      <Real unit="N.m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="tau_w1" valueReference="9" causality="parameter" variability="fixed" initial="exact"
      description="Current torque amplitude (Section 6)">
      <Real unit="N.m" start="0.8"/></ScalarVariable>
    <ScalarVariable name="w_w" valueReference="10" causality="parameter" variability="fixed" initial="exact"
      description="Current torque angular frequency (Section 6)">
      <Real unit="rad/s" start="0.8"/></ScalarVariable>
    <ScalarVariable name="phase_w" valueReference="11" causality="parameter" variability="fixed" initial="exact"
      description="Current torque phase (Section 6)">
      <Real unit="rad" start="0.7853981633974483"/></ScalarVariable>
    <ScalarVariable name="k_w" valueReference="12" causality="parameter" variability="fixed" initial="exact"
      description="Yaw acceleration per N.m: 1/0.375 kg.m2, the estimated short-axis inertia (findings.md), as k2 of eq. (26)">
      <Real unit="1/(kg.m2)" start="2.6666666666666665"/></ScalarVariable>
    <!-- The independent variable (FMI 3.0 requires one; the same value references in both). -->
    <ScalarVariable name="time" valueReference="13" causality="independent" variability="continuous"
      description="Simulation time">
      <Real unit="s"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="6 7 8 9 10 11 12 13"/>
      <Unknown index="3" dependencies="6 7 8 9 10 11 12 13"/>
      <Unknown index="4" dependencies="6 7 8 9 10 11 12 13"/>
      <Unknown index="5" dependencies="6 7 8 9 10 11 12 13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
