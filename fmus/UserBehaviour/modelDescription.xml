<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="UserBehaviour"
  guid="{3f6c2a9e-7d41-4b8e-9a35-1c2d7e4f8b60}"
  description="Simulated people for the twin's scenarios; the 'scenario' parameter selects the behaviour profile"
  generationTool="twin"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="UserBehaviour"
    canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    canNotUseMemoryManagementFunctions="false"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0">
    <SourceFiles>
      <File name="fmi2_cs.c"/>
      <File name="rng.c"/>
      <File name="model.c"/>
      <File name="reaching.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <!-- One study unit of the Reacher study is 0.04 m: the targets at 9 su stand 0.36 m off the shoulder. -->
    <Unit name="su"><BaseUnit m="1" factor="0.04"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Scenario">
      <Enumeration>
        <Item name="reaching" value="1" description="Target stimuli of the serial-reaction-time reaching task"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Calls made in the wrong state, bad arguments and model errors"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="80" stepSize="0.02"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="scenario" valueReference="0" causality="parameter" variability="fixed" description="Behaviour profile to simulate">
      <Enumeration declaredType="Scenario" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="seed" valueReference="1" causality="parameter" variability="fixed" description="Seed of the random stream; the same seed gives the same behaviour">
      <Integer start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="control_period" valueReference="2" causality="parameter" variability="fixed" description="Duration of one behaviour step; communication steps must be whole multiples of it">
      <Real unit="s" start="0.02" min="1e-6"/></ScalarVariable>

    <!-- 4 --><ScalarVariable name="reaching.episode_steps" valueReference="3" causality="parameter" variability="fixed" description="Steps in an episode; the target curriculum switches halfway">
      <Integer start="4000" min="1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="reaching.max_target_steps" valueReference="4" causality="parameter" variability="fixed" description="A target stays up at most this many steps unless touched">
      <Integer start="200" min="1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="reaching.isi_steps" valueReference="5" causality="parameter" variability="fixed" description="Inter-stimulus interval between a target and the next, in steps">
      <Integer start="50" min="1"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="reaching.p_right" valueReference="6" causality="parameter" variability="fixed" description="Probability that a target appears at x = +offset in the second half of the episode (the study's frequency condition)">
      <Real start="0.5" min="0" max="1"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="reaching.target_offset" valueReference="7" causality="parameter" variability="fixed" description="Distance of the targets from the shoulder along x and along z">
      <Real unit="su" start="9" min="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="reaching.target_height" valueReference="8" causality="parameter" variability="fixed" description="Height of the targets above the shoulder">
      <Real unit="su" start="9"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="reaching.touch_reward" valueReference="9" causality="parameter" variability="fixed" description="Reward for touching a target at its onset">
      <Real start="1"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="reaching.touch_decay" valueReference="10" causality="parameter" variability="fixed" description="Touch reward lost per step between onset and touch">
      <Real start="0.001"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="reaching.motion_penalty" valueReference="11" causality="parameter" variability="fixed" description="Penalty per study unit the hand moves in a step">
      <Real start="0.0001"/></ScalarVariable>

    <!-- 13 --><ScalarVariable name="reaching.touch" valueReference="12" causality="input" variability="discrete" description="The robot's hand touches the current target">
      <Boolean start="false"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="reaching.hand_x" valueReference="13" causality="input" variability="continuous" description="Hand position relative to the shoulder, x (right)">
      <Real unit="su" start="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="reaching.hand_y" valueReference="14" causality="input" variability="continuous" description="Hand position relative to the shoulder, y (up)">
      <Real unit="su" start="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="reaching.hand_z" valueReference="15" causality="input" variability="continuous" description="Hand position relative to the shoulder, z (forward)">
      <Real unit="su" start="0"/></ScalarVariable>

    <!-- 17 --><ScalarVariable name="reaching.target_x" valueReference="16" causality="output" variability="discrete" description="Current target relative to the shoulder, x; 0 when no target is shown">
      <Real unit="su"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="reaching.target_y" valueReference="17" causality="output" variability="discrete" description="Current target relative to the shoulder, y; 0 when no target is shown">
      <Real unit="su"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="reaching.target_z" valueReference="18" causality="output" variability="discrete" description="Current target relative to the shoulder, z; 0 when no target is shown">
      <Real unit="su"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="reaching.target_present" valueReference="19" causality="output" variability="discrete" description="A target is shown">
      <Boolean/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="reaching.steps_since_onset" valueReference="20" causality="output" variability="discrete" description="Steps since the current target appeared">
      <Integer/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="reaching.isi" valueReference="21" causality="output" variability="discrete" description="Within the inter-stimulus interval">
      <Boolean/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="reaching.isi_end" valueReference="22" causality="output" variability="discrete" description="Last step of the inter-stimulus interval, one step before the next target appears">
      <Boolean/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="reaching.reward_touch" valueReference="23" causality="output" variability="discrete" description="Touch reward of this step: touch_reward - touch_decay * steps since onset on a touch, else 0">
      <Real/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="reaching.penalty_motion" valueReference="24" causality="output" variability="discrete" description="Motion penalty of this step: motion_penalty * hand displacement in su">
      <Real/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="reaching.reward" valueReference="25" causality="output" variability="discrete" description="Reward of this step: reward_touch - penalty_motion">
      <Real/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="reaching.targets_presented" valueReference="26" causality="output" variability="discrete" description="Targets shown so far">
      <Integer/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="reaching.targets_touched" valueReference="27" causality="output" variability="discrete" description="Targets touched so far">
      <Integer/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="reaching.curriculum_phase" valueReference="28" causality="output" variability="discrete" description="Curriculum half: 1 draws both axes 50-50, 2 draws x with p_right">
      <Integer/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="reaching.step_count" valueReference="29" causality="output" variability="discrete" description="Behaviour steps taken">
      <Integer/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="17"/><Unknown index="18"/><Unknown index="19"/><Unknown index="20"/><Unknown index="21"/>
      <Unknown index="22"/><Unknown index="23"/><Unknown index="24"/><Unknown index="25"/><Unknown index="26"/>
      <Unknown index="27"/><Unknown index="28"/><Unknown index="29"/><Unknown index="30"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="17"/><Unknown index="18"/><Unknown index="19"/><Unknown index="20"/><Unknown index="21"/>
      <Unknown index="22"/><Unknown index="23"/><Unknown index="24"/><Unknown index="25"/><Unknown index="26"/>
      <Unknown index="27"/><Unknown index="28"/><Unknown index="29"/><Unknown index="30"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
