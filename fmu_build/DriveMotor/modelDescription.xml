<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="DriveMotor"
  guid="{8d2e4c17-5b3a-4f69-a0c2-2388099c6c10}"
  description="DC motor, voltage U an input: L di/dt = U - R i - kt wm, tau = kt i; J = 0: wm = w (speed in, torque out), J &gt; 0: J dwm/dt = kt i + tauFlange (torque in, speed out)"
  generationTool="hand-written (fmu_build/common + fmu_build/DriveMotor)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="DriveMotor"
    completedIntegratorStepNotNeeded="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"
    canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="fmi2Functions.c"/>
      <File name="instance.c"/>
      <File name="cvode_driver.c"/>
      <File name="model.c"/>
      <File name="stateless_hooks.c"/>
      <File name="lti.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation
    modelIdentifier="DriveMotor"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"
    canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="fmi2Functions.c"/>
      <File name="instance.c"/>
      <File name="cvode_driver.c"/>
      <File name="model.c"/>
      <File name="stateless_hooks.c"/>
      <File name="lti.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="A/s"><BaseUnit A="1" s="-1"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="Ohm"><BaseUnit kg="1" m="2" s="-3" A="-2"/></Unit>
    <Unit name="H"><BaseUnit kg="1" m="2" s="-2" A="-2"/></Unit>
    <Unit name="N.m/A"><BaseUnit kg="1" m="2" s="-2" A="-1"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="stiffness switches and contact changes"/>
    <Category name="logStatusError" description="refused calls and solver failures"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="0.025132741228718345" stepSize="0.00019634954084936207"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Time"><Real unit="s"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="i" valueReference="1" causality="output" variability="continuous" initial="calculated" description="Armature current (state, starts at i_start)"><Real unit="A"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="der(i)" valueReference="2" causality="local" variability="continuous" description="Time derivative of the armature current"><Real unit="A/s" derivative="2"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="w" valueReference="3" causality="input" variability="continuous" description="Speed of the driven flange = rotor speed while J = 0 (must stay 0 while J &gt; 0)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="tau" valueReference="4" causality="output" variability="continuous" initial="calculated" description="Electromagnetic torque kt*i (J = 0: the torque on the driven flange)"><Real unit="N.m"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="U" valueReference="5" causality="input" variability="continuous" description="Armature voltage"><Real unit="V" start="81"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="R" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Armature resistance"><Real unit="Ohm" start="0.1" min="0"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="L" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Armature inductance"><Real unit="H" start="0.0001" min="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="kt" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Torque constant (= back-emf constant in V.s/rad)"><Real unit="N.m/A" start="0.5" min="0"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="i_start" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Initial armature current"><Real unit="A" start="0"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="J" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Rotor inertia: 0 = the rotor is part of the driven body (port: w in, tau out); &gt; 0 = a rotor of its own (port: tauFlange in, wm out)"><Real unit="kg.m2" start="0" min="0"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="tauFlange" valueReference="11" causality="input" variability="continuous" description="Torque of the driven flange on the rotor while J &gt; 0 (must stay 0 while J = 0)"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="wm" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Rotor speed: the state wr while J &gt; 0 (starts at wm_start), the input w while J = 0"><Real unit="rad/s"/></ScalarVariable>
    <!-- index 14 --><ScalarVariable name="der(wr)" valueReference="13" causality="local" variability="continuous" description="Rotor acceleration (kt*i + tauFlange)/J; 0 while J = 0"><Real unit="rad/s2" derivative="16"/></ScalarVariable>
    <!-- index 15 --><ScalarVariable name="wm_start" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="Initial rotor speed while J &gt; 0 (must be 0 while J = 0)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 16 --><ScalarVariable name="wr" valueReference="15" causality="local" variability="continuous" initial="calculated" description="Rotor speed state (starts at wm_start; moves only while J &gt; 0)"><Real unit="rad/s"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/><Unknown index="5"/><Unknown index="13" dependencies="4 16" dependenciesKind="dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/><Unknown index="14"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/><Unknown index="3"/><Unknown index="5"/><Unknown index="13"/><Unknown index="14"/><Unknown index="16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
