<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="Types3"
  instantiationToken="{5b0d3f6e-9a41-4c2e-8f7d-2e6c1a9b3d58}"
  description="Every FMI 3.0 variable type, scalar and array, fed through with a change each step (a test model)"
  generationTool="twin"
  variableNamingConvention="structured">

  <CoSimulation
    modelIdentifier="Types3"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="idle" value="1" description="waiting"/>
      <Item name="busy" value="2" description="working"/>
      <Item name="done" value="3" description="finished"/>
    </EnumerationType>
  </TypeDefinitions>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>

  <ModelVariables>
    <Float64 name="gain" valueReference="0" causality="parameter" variability="fixed" start="2" unit="1" description="scales the Float inputs"/>
    <Float32 name="Float32_in" valueReference="1" causality="input" variability="continuous" start="0.5" unit="1" description="Float32 input"/>
    <Float32 name="Float32_out" valueReference="2" causality="output" variability="continuous" unit="1" description="gain * Float32_in + time"/>
    <Float64 name="Float64_in" valueReference="3" causality="input" variability="continuous" start="0.25" unit="1" description="Float64 input"/>
    <Float64 name="Float64_out" valueReference="4" causality="output" variability="continuous" unit="1" description="gain * Float64_in + time"/>
    <Int8 name="Int8_in" valueReference="5" causality="input" variability="discrete" start="-8" description="Int8 input"/>
    <Int8 name="Int8_out" valueReference="6" causality="output" variability="discrete" description="Int8_in + steps"/>
    <UInt8 name="UInt8_in" valueReference="7" causality="input" variability="discrete" start="8" description="UInt8 input"/>
    <UInt8 name="UInt8_out" valueReference="8" causality="output" variability="discrete" description="UInt8_in + steps, modulo 256"/>
    <Int16 name="Int16_in" valueReference="9" causality="input" variability="discrete" start="-16" description="Int16 input"/>
    <Int16 name="Int16_out" valueReference="10" causality="output" variability="discrete" description="Int16_in + steps"/>
    <UInt16 name="UInt16_in" valueReference="11" causality="input" variability="discrete" start="16" description="UInt16 input"/>
    <UInt16 name="UInt16_out" valueReference="12" causality="output" variability="discrete" description="UInt16_in + steps"/>
    <Int32 name="Int32_in" valueReference="13" causality="input" variability="discrete" start="-32" description="Int32 input"/>
    <Int32 name="Int32_out" valueReference="14" causality="output" variability="discrete" description="Int32_in + steps"/>
    <UInt32 name="UInt32_in" valueReference="15" causality="input" variability="discrete" start="32" description="UInt32 input"/>
    <UInt32 name="UInt32_out" valueReference="16" causality="output" variability="discrete" description="UInt32_in + steps"/>
    <Int64 name="Int64_in" valueReference="17" causality="input" variability="discrete" start="-64" description="Int64 input"/>
    <Int64 name="Int64_out" valueReference="18" causality="output" variability="discrete" description="Int64_in + steps"/>
    <UInt64 name="UInt64_in" valueReference="19" causality="input" variability="discrete" start="64" description="UInt64 input"/>
    <UInt64 name="UInt64_out" valueReference="20" causality="output" variability="discrete" description="UInt64_in + steps"/>
    <Boolean name="Boolean_in" valueReference="21" causality="input" variability="discrete" start="true" description="Boolean input"/>
    <Boolean name="Boolean_out" valueReference="22" causality="output" variability="discrete" description="Boolean_in XOR (steps odd)"/>
    <Enumeration name="Enumeration_in" valueReference="23" declaredType="Mode" causality="input" variability="discrete" start="1" description="Enumeration input"/>
    <Enumeration name="Enumeration_out" valueReference="24" declaredType="Mode" causality="output" variability="discrete" description="Enumeration_in advanced by steps, cyclically"/>
    <String name="String_in" valueReference="25" causality="input" variability="discrete" description="String input (up to 63 bytes)">
      <Start value="hello"/>
    </String>
    <String name="String_out" valueReference="26" causality="output" variability="discrete" description="String_in, then ' #' and steps"/>
    <Binary name="Binary_in" valueReference="27" causality="input" variability="discrete" maxSize="64" description="Binary input (up to 64 bytes)">
      <Start value="010203"/>
    </Binary>
    <Binary name="Binary_out" valueReference="28" causality="output" variability="discrete" description="Binary_in reversed, then steps modulo 256"/>
    <Float64 name="vector_in" valueReference="29" causality="input" variability="continuous" start="1 2 3" unit="1" description="a Float64 array input">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="vector_out" valueReference="30" causality="output" variability="continuous" unit="1" description="gain * vector_in[i] * i + time">
      <Dimension start="3"/>
    </Float64>
    <Int32 name="matrix_in" valueReference="31" causality="input" variability="discrete" start="11 12 21 22" description="an Int32 2x2 array input, row-major">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Int32>
    <Int32 name="matrix_out" valueReference="32" causality="output" variability="discrete" description="matrix_in + steps">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Int32>
    <UInt64 name="steps" valueReference="33" causality="output" variability="discrete" description="steps taken"/>
    <Float64 name="time" valueReference="34" causality="independent" variability="continuous" unit="s" description="simulation time"/>
  </ModelVariables>

  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="4"/>
    <Output valueReference="6"/>
    <Output valueReference="8"/>
    <Output valueReference="10"/>
    <Output valueReference="12"/>
    <Output valueReference="14"/>
    <Output valueReference="16"/>
    <Output valueReference="18"/>
    <Output valueReference="20"/>
    <Output valueReference="22"/>
    <Output valueReference="24"/>
    <Output valueReference="26"/>
    <Output valueReference="28"/>
    <Output valueReference="30"/>
    <Output valueReference="32"/>
    <Output valueReference="33"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
  </ModelStructure>

</fmiModelDescription>
