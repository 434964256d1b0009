<?xml version="1.0" encoding="UTF-8"?>
<!-- Counter3 (cargo-cosim tests): see counter3.c for the model and the value references. -->
<fmiModelDescription fmiVersion="3.0" modelName="Counter3" instantiationToken="{3c0d3b2e-77a1-4c55-9f0e-1a2b3c4d5e63}"
    description="Counter that ends the simulation the FMI 3.0 way, with Float64, Float32, Int32, Int8, UInt16, Boolean, String and Enumeration variables"
    generationTool="cargo-cosim tests" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Counter3" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <EnumerationType name="Phase">
      <Item name="low" value="1" description="count mod 3 = 0"/>
      <Item name="mid" value="2" description="count mod 3 = 1"/>
      <Item name="high" value="3" description="count mod 3 = 2"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time."/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" start="0.5" description="Float64 input."/>
    <Float32 name="f_in" valueReference="2" causality="input" variability="continuous" start="0.25" description="Float32 input."/>
    <Float64 name="y" valueReference="3" causality="output" variability="continuous" initial="exact" start="0" description="(u + f_in + 1) t + count, t the start of the last step."/>
    <Float32 name="y32" valueReference="4" causality="output" variability="continuous" initial="exact" start="0" description="y as Float32."/>
    <Int32 name="k_in" valueReference="5" causality="input" variability="discrete" start="1" description="Increment of the count per step."/>
    <Int32 name="count" valueReference="6" causality="output" variability="discrete" initial="exact" start="0" description="The count."/>
    <Int8 name="n_stop" valueReference="7" causality="parameter" variability="fixed" start="20" description="The count at which the simulation ends."/>
    <UInt16 name="triple" valueReference="8" causality="output" variability="discrete" initial="exact" start="0" description="3 count."/>
    <Boolean name="b_in" valueReference="9" causality="input" variability="discrete" start="false" description="Inverts even."/>
    <Boolean name="even" valueReference="10" causality="output" variability="discrete" initial="exact" start="true" description="count is even, unless b_in."/>
    <String name="label" valueReference="11" causality="parameter" variability="fixed" description="A String parameter."><Start value="step"/></String>
    <Enumeration name="phase" valueReference="12" declaredType="Phase" causality="output" variability="discrete" initial="exact" start="1" description="1 + count mod 3."/>
    <Int32 name="end_mode" valueReference="13" causality="parameter" variability="fixed" start="0" description="How the last step ends: 0 terminateSimulation, 1 earlyReturn (not allowed), 2 fmi3Discard."/>
    <Float64 name="offset" valueReference="14" causality="structuralParameter" variability="fixed" start="0" description="Added to y (a structural parameter: set in Configuration Mode)."/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
