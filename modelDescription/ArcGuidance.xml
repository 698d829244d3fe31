<?xml version="1.0" encoding="UTF-8"?>
<!--
  ArcGuidance: line-of-sight guidance on the arc of Section 6, producing the attitude references and their rates
  Part of the arc experiment (docs/arc.md): every model and value here is the project's choice,
  not the paper's (the paper gives no model for the motion along its arc of Figs. 8-11).

  This file is the single source of truth for the FMU's interface: build.rs reads it and generates
  the typed value-reference constants the model code uses, and `cargo xtask dist` ships it as the
  FMU's modelDescription.xml. Value references are dense (0..N-1) and unique across types.
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ArcGuidance"
  guid="{8ec6203e-15eb-4e25-85fc-bf5256daaf88}"
  description="Line-of-sight guidance on the quarter arc of Section 6 (project model, docs/arc.md)"
  author="spherical-hsmc contributors"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="hand-written (spherical-hsmc)"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="ArcGuidance"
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
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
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
    <ScalarVariable name="x" valueReference="0" causality="input" variability="continuous"
      description="Measured horizontal position">
      <Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="input" variability="continuous"
      description="Measured vertical position">
      <Real unit="m" start="0.5"/></ScalarVariable>
    <ScalarVariable name="phi_ref" valueReference="2" causality="output" variability="continuous" initial="calculated"
      description="Roll reference: level">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="theta_ref" valueReference="3" causality="output" variability="continuous" initial="calculated"
      description="Pitch reference: level">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="psi_ref" valueReference="4" causality="output" variability="continuous" initial="calculated"
      description="Heading reference: line of sight on the arc">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="psi_ref_rate" valueReference="5" causality="output" variability="continuous" initial="calculated"
      description="Its rate fed forward: the arc tangent rate speed / radius while on the arc">
      <Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="psi_ref_acc" valueReference="6" causality="output" variability="continuous" initial="calculated"
      description="Its second derivative fed forward (0 on the arc)">
      <Real unit="rad/s2"/></ScalarVariable>
    <ScalarVariable name="x_ref" valueReference="7" causality="output" variability="continuous" initial="calculated"
      description="The reference point moving along the arc at the speed: radius sin(theta_d)">
      <Real unit="m"/></ScalarVariable>
    <ScalarVariable name="y_ref" valueReference="8" causality="output" variability="continuous" initial="calculated"
      description="radius cos(theta_d)">
      <Real unit="m"/></ScalarVariable>
    <ScalarVariable name="heading_ref" valueReference="9" causality="output" variability="continuous" initial="calculated"
      description="The arc tangent heading at the reference point, theta_d">
      <Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="radius" valueReference="10" causality="parameter" variability="fixed" initial="exact"
      description="Arc radius (Section 6), centre at the origin">
      <Real unit="m" start="0.5"/></ScalarVariable>
    <ScalarVariable name="speed" valueReference="11" causality="parameter" variability="fixed" initial="exact"
      description="Speed along the arc (project choice, as PlanarMotion.speed)">
      <Real unit="m/s" start="0.1"/></ScalarVariable>
    <ScalarVariable name="lookahead" valueReference="12" causality="parameter" variability="fixed" initial="exact"
      description="Line-of-sight lookahead distance (project choice)">
      <Real unit="m" start="0.25"/></ScalarVariable>
    <ScalarVariable name="theta_end" valueReference="13" causality="parameter" variability="fixed" initial="exact"
      description="End of the arc (Section 6: theta from 0 to pi/2); the reference point stops there">
      <Real unit="rad" start="1.5707963267948966"/></ScalarVariable>
    <!-- The independent variable (FMI 3.0 requires one; the same value references in both). -->
    <ScalarVariable name="time" valueReference="14" causality="independent" variability="continuous"
      description="Simulation time">
      <Real unit="s"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="1 2"/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="11 12 13 14"/>
      <Unknown index="4" dependencies="11 12 13 14"/>
      <Unknown index="5" dependencies="1 2 11 12 13 14"/>
      <Unknown index="6" dependencies="11 12 13 14"/>
      <Unknown index="7" dependencies="11 12 13 14"/>
      <Unknown index="8" dependencies="11 12 13 14"/>
      <Unknown index="9" dependencies="11 12 13 14"/>
      <Unknown index="10" dependencies="11 12 13 14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
