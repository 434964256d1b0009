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
    <String name="label" valueReference="9" causality="input" variability="discrete" description="Labels (at most 15 bytes each), label[i] = &quot;L&lt;i&gt;&quot; by default."><Dimension valueReference="1"/><Start value="L1"/><Start value="L2"/><Start value="L3"/></String>
    <String name="label_out" valueReference="10" causality="output" variability="discrete" description="label[i] followed by '!'."><Dimension valueReference="1"/></String>
    <Binary name="blob" valueReference="11" causality="input" variability="discrete" maxSize="8" description="Blobs (at most 8 bytes each), blob[i] = the one byte i by default."><Dimension valueReference="1"/><Start value="01"/><Start value="02"/><Start value="03"/></Binary>
    <Binary name="blob_out" valueReference="12" causality="output" variability="discrete" description="blob[i] with every byte + 1 (mod 256)."><Dimension valueReference="1"/></Binary>
    <Float64 name="blob_sum" valueReference="13" causality="output" variability="discrete" description="1000 times the bytes of blob[i] plus the sum of its bytes."><Dimension valueReference="1"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies="3 5"/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="10" dependencies="9"/>
    <Output valueReference="12" dependencies="11"/>
    <Output valueReference="13" dependencies="11"/>
    <InitialUnknown valueReference="4" dependencies="2 3 5"/>
    <InitialUnknown valueReference="10" dependencies="9"/>
    <InitialUnknown valueReference="12" dependencies="11"/>
    <InitialUnknown valueReference="13" dependencies="11"/>
  </ModelStructure>
</fmiModelDescription>
