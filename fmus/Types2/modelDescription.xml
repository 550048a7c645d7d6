<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Types2"
  guid="{c2a94e17-6d3b-4f80-a5e9-81b7d04f6c23}"
  description="Every FMI 2.0 variable type fed through with a change each step (a test model)"
  generationTool="twin"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Types2"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0">
    <SourceFiles>
      <File name="fmi2_cs.c"/>
      <File name="model.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="1"/>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="idle" value="1" description="waiting"/>
        <Item name="busy" value="2" description="working"/>
        <Item name="done" value="3" description="finished"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="gain" valueReference="0" causality="parameter" variability="fixed" description="scales Real_in"><Real start="2" unit="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="Real_in" valueReference="1" causality="input" variability="continuous" description="Real input"><Real start="0.25" unit="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="Real_out" valueReference="2" causality="output" variability="continuous" initial="calculated" description="gain * Real_in + time"><Real unit="1"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="Integer_in" valueReference="3" causality="input" variability="discrete" description="Integer input"><Integer start="-32"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="Integer_out" valueReference="4" causality="output" variability="discrete" initial="calculated" description="Integer_in + steps"><Integer/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="Boolean_in" valueReference="5" causality="input" variability="discrete" description="Boolean input"><Boolean start="true"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="Boolean_out" valueReference="6" causality="output" variability="discrete" initial="calculated" description="Boolean_in XOR (steps odd)"><Boolean/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="Enumeration_in" valueReference="7" causality="input" variability="discrete" description="Enumeration input"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="Enumeration_out" valueReference="8" causality="output" variability="discrete" initial="calculated" description="Enumeration_in advanced by steps, cyclically"><Enumeration declaredType="Mode"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="String_in" valueReference="9" causality="input" variability="discrete" description="String input (up to 63 bytes)"><String start="hello"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="String_out" valueReference="10" causality="output" variability="discrete" initial="calculated" description="String_in, then ' #' and steps"><String/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="steps" valueReference="11" causality="output" variability="discrete" initial="calculated" description="steps taken"><Integer/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3"/>
      <Unknown index="5"/>
      <Unknown index="7"/>
      <Unknown index="9"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="5"/>
      <Unknown index="7"/>
      <Unknown index="9"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
