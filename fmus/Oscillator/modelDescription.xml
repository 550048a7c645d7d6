<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Oscillator"
  guid="{a8d5e3c1-42f7-4e0b-b9d6-5f1e2c3a7b94}"
  description="Damped mass-spring oscillator m*a + c*v + k*x = force, integrated with fixed-step RK4"
  generationTool="twin"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Oscillator"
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
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Calls made in the wrong state, bad arguments and model errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="mass" valueReference="0" causality="parameter" variability="fixed" description="Mass">
      <Real unit="kg" start="1" min="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="stiffness" valueReference="1" causality="parameter" variability="fixed" description="Spring stiffness">
      <Real unit="N/m" start="39.47841760435743" min="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="damping" valueReference="2" causality="parameter" variability="fixed" description="Viscous damping">
      <Real unit="N.s/m" start="0.5" min="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="x0" valueReference="3" causality="parameter" variability="fixed" description="Initial position">
      <Real unit="m" start="1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="v0" valueReference="4" causality="parameter" variability="fixed" description="Initial velocity">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="max_substep" valueReference="5" causality="parameter" variability="fixed" description="Largest internal integration step">
      <Real unit="s" start="0.001" min="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="force" valueReference="6" causality="input" variability="continuous" description="External force, held over a communication step">
      <Real unit="N" start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="x" valueReference="7" causality="output" variability="continuous" description="Position">
      <Real unit="m"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="v" valueReference="8" causality="output" variability="continuous" description="Velocity">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="a" valueReference="9" causality="output" variability="continuous" description="Acceleration">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="substeps" valueReference="10" causality="output" variability="discrete" description="Internal integration steps taken">
      <Integer/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="8"/><Unknown index="9"/><Unknown index="10"/><Unknown index="11"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="8"/><Unknown index="9"/><Unknown index="10"/><Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
