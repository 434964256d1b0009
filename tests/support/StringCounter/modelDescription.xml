<?xml version="1.0" encoding="UTF-8"?>
<!-- StringCounter (cargo-cosim tests): see string_counter.c for the model and the value references. -->
<fmiModelDescription fmiVersion="2.0" modelName="StringCounter" guid="{6f1c1b58-3b0e-4d6e-9a53-5c0f1e2d7a41}"
    description="Counter that ends the simulation the FMI 2.0 way, with Real, Integer, Boolean, String and Enumeration variables"
    generationTool="cargo-cosim tests" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="StringCounter" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <SimpleType name="Phase">
      <Enumeration>
        <Item name="low" value="1" description="count mod 3 = 0"/>
        <Item name="mid" value="2" description="count mod 3 = 1"/>
        <Item name="high" value="3" description="count mod 3 = 2"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.1"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="gain" valueReference="0" causality="parameter" variability="fixed" description="Gain on the input u."><Real start="2"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="Real input."><Real start="0.5"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="exact" description="(gain u + 1) t + count, t the start of the last step."><Real start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="n_stop" valueReference="0" causality="parameter" variability="fixed" description="The count at which the simulation ends."><Integer start="20"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="k_in" valueReference="1" causality="input" variability="discrete" description="Increment of the count per step."><Integer start="1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="count" valueReference="2" causality="output" variability="discrete" initial="exact" description="The count."><Integer start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="phase" valueReference="3" causality="output" variability="discrete" initial="exact" description="1 + count mod 3."><Enumeration declaredType="Phase" start="1"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="b_in" valueReference="0" causality="input" variability="discrete" description="Inverts even."><Boolean start="false"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="even" valueReference="1" causality="output" variability="discrete" initial="calculated" description="count is even, unless b_in."><Boolean/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed" description="First word of s_out."><String start="step"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="s_in" valueReference="1" causality="input" variability="discrete" description="Last word of s_out."><String start="none"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="s_out" valueReference="2" causality="output" variability="discrete" initial="calculated" description="label, count and s_in."><String/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="12" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9" dependencies="8"/>
      <Unknown index="12" dependencies="10 11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
