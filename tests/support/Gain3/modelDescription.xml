<?xml version="1.0" encoding="UTF-8"?>
<!-- Gain3 (cargo-cosim tests): see gain3.c for the model and the value references. -->
<fmiModelDescription fmiVersion="3.0" modelName="Gain3" instantiationToken="{9e4b7c21-3f58-4d0a-b6c1-2d8e5f7a9b04}"
    description="Element-wise gain y = k u + bias on arrays of n elements, n a structural parameter"
    generationTool="cargo-cosim tests" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Gain3" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time."/>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="3" min="1" max="16" description="The size of k, u and y (set in Configuration Mode)."/>
    <Float64 name="k" valueReference="2" causality="parameter" variability="fixed" start="1 2 3" description="Gains, k[i] = i by default."><Dimension valueReference="1"/></Float64>
    <Float64 name="u" valueReference="3" causality="input" variability="continuous" start="0.25 0.5 0.75" description="Inputs, u[i] = i/4 by default."><Dimension valueReference="1"/></Float64>
    <Float64 name="y" valueReference="4" causality="output" variability="continuous" description="y[i] = k[i] u[i] + bias."><Dimension valueReference="1"/></Float64>
    <Float64 name="bias" valueReference="5" causality="input" variability="continuous" start="0" description="Added to every y[i]."/>
    <Float64 name="total" valueReference="6" causality="local" variability="continuous" description="The sum of k[i] u[i]."/>
    <UInt64 name="m" valueReference="7" causality="output" variability="constant" start="4" description="A constant, 4 (a size for another instance's n)."/>
    <Float64 name="half" valueReference="8" causality="output" variability="constant" start="0.5" description="A constant, 0.5."/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies="3 5"/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <InitialUnknown valueReference="4" dependencies="2 3 5"/>
  </ModelStructure>
</fmiModelDescription>
