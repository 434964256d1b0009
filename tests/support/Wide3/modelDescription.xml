<?xml version="1.0" encoding="UTF-8"?>
<!-- Wide3 (cargo-cosim tests): see wide3.c for the model and the value references. -->
<fmiModelDescription fmiVersion="3.0" modelName="Wide3" instantiationToken="{5a1de3f0-0c64-4b8e-9d2b-6e7f8a9b0c31}"
    description="Steps counted onto Int64, UInt32 and UInt64 inputs, bytes of a Binary input shifted by one"
    generationTool="cargo-cosim tests" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Wide3" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time."/>
    <Int64 name="i64_in" valueReference="1" causality="input" variability="discrete" start="0" description="Int64 input."/>
    <Int64 name="i64_out" valueReference="2" causality="output" variability="discrete" initial="exact" start="0" description="i64_in + steps done."/>
    <UInt32 name="u32_in" valueReference="3" causality="input" variability="discrete" start="0" description="UInt32 input."/>
    <UInt32 name="u32_out" valueReference="4" causality="output" variability="discrete" initial="exact" start="0" description="u32_in + steps done (mod 2^32)."/>
    <UInt64 name="u64_in" valueReference="5" causality="input" variability="discrete" start="0" description="UInt64 input."/>
    <UInt64 name="u64_out" valueReference="6" causality="output" variability="discrete" initial="exact" start="0" description="u64_in + steps done (mod 2^64)."/>
    <Binary name="bin_in" valueReference="7" causality="input" variability="discrete" maxSize="64" description="Binary input (at most 64 bytes)."><Start value=""/></Binary>
    <Binary name="bin_out" valueReference="8" causality="output" variability="discrete" initial="exact" description="bin_in with every byte + 1 (mod 256)."><Start value=""/></Binary>
    <Int32 name="i64_low" valueReference="9" causality="output" variability="discrete" initial="exact" start="0" description="i64_in mod 2^20."/>
    <Int32 name="u64_low" valueReference="10" causality="output" variability="discrete" initial="exact" start="0" description="u64_in mod 2^20."/>
    <Int32 name="bin_len" valueReference="11" causality="output" variability="discrete" initial="exact" start="0" description="The length of bin_in in bytes."/>
    <Int32 name="bin_sum" valueReference="12" causality="output" variability="discrete" initial="exact" start="0" description="The sum of the bytes of bin_in."/>
    <Float64 name="vec_in" valueReference="13" causality="input" variability="discrete" start="1 2 3" description="Float64 array input."><Dimension start="3"/></Float64>
    <Float64 name="vec_out" valueReference="14" causality="output" variability="discrete" initial="exact" start="0 0 0" description="vec_in + steps done * gains."><Dimension start="3"/></Float64>
    <Int32 name="gains" valueReference="15" causality="parameter" variability="fixed" start="1 1 1" description="Int32 array parameter."><Dimension start="3"/></Int32>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
