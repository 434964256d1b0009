<?xml version="1.0" encoding="UTF-8"?>
<!-- Arrays3 (cargo-cosim tests): see arrays3.c for the model and the value references. -->
<fmiModelDescription fmiVersion="3.0" modelName="Arrays3" instantiationToken="{0c9a7d52-3e1b-4f6a-8b2d-a13e5f7c9d04}"
    description="Float64, String, Binary and Enumeration arrays in and out, each output a closed form of its input and the steps done"
    generationTool="cargo-cosim tests" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Arrays3" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="off" value="1"/>
      <Item name="low" value="2"/>
      <Item name="high" value="5"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time."/>
    <Float64 name="x_in" valueReference="1" causality="input" variability="discrete" start="0.5" description="Float64 input."/>
    <Float64 name="x_out" valueReference="2" causality="output" variability="discrete" initial="exact" start="0" description="x_in + steps done."/>
    <Float64 name="v_in" valueReference="3" causality="input" variability="discrete" start="1 2 3" description="Float64 array input."><Dimension start="3"/></Float64>
    <Float64 name="v_out" valueReference="4" causality="output" variability="discrete" initial="exact" start="0 0 0" description="v_in[i] + i steps done."><Dimension start="3"/></Float64>
    <Float64 name="w_in" valueReference="5" causality="input" variability="discrete" start="10 20" description="Float64 array input."><Dimension start="2"/></Float64>
    <Float64 name="w_out" valueReference="6" causality="output" variability="discrete" initial="exact" start="0 0" description="w_in[i] + 100 steps done."><Dimension start="2"/></Float64>
    <Float64 name="m_out" valueReference="7" causality="output" variability="discrete" initial="exact" start="0 0 0 0" description="(10 r + c) steps done."><Dimension start="2"/><Dimension start="2"/></Float64>
    <Float64 name="y_in" valueReference="8" causality="input" variability="discrete" start="0" description="Float64 input."/>
    <Float64 name="y_out" valueReference="9" causality="output" variability="discrete" initial="exact" start="0" description="y_in + steps done."/>
    <String name="s_in" valueReference="10" causality="input" variability="discrete" description="String array input (at most 31 bytes each)."><Dimension start="3"/><Start value="a"/><Start value="b"/><Start value="c"/></String>
    <String name="s_out" valueReference="11" causality="output" variability="discrete" initial="exact" description="s_in[i] in upper case, then '#' and the steps done."><Dimension start="3"/><Start value=""/><Start value=""/><Start value=""/></String>
    <Binary name="b_in" valueReference="12" causality="input" variability="discrete" maxSize="16" description="Binary array input (at most 16 bytes each)."><Dimension start="2"/><Start value="01"/><Start value=""/></Binary>
    <Binary name="b_out" valueReference="13" causality="output" variability="discrete" initial="exact" description="b_in[i] with every byte + steps done (mod 256)."><Dimension start="2"/><Start value=""/><Start value=""/></Binary>
    <Int32 name="b_len" valueReference="14" causality="output" variability="discrete" initial="exact" start="0 0" description="The length of b_in[i] in bytes."><Dimension start="2"/></Int32>
    <Int32 name="b_wsum" valueReference="15" causality="output" variability="discrete" initial="exact" start="0 0" description="The sum over k of k times byte k of b_in[i] (k = 1, 2, ...)."><Dimension start="2"/></Int32>
    <Enumeration name="modes" valueReference="16" declaredType="Mode" causality="parameter" variability="fixed" start="1 2" description="Enumeration array parameter."><Dimension start="2"/></Enumeration>
    <Int32 name="mode_sum" valueReference="17" causality="output" variability="discrete" initial="exact" start="0" description="modes[1] + 10 modes[2] (their values)."/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="15" dependencies=""/>
    <Output valueReference="17" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
