<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ShaftLoad"
  guid="{c41a7e93-2d58-4b1f-8e6a-2388099c6c11}"
  description="Torsional shaft driving a load inertia with viscous friction against a load torque, speed in, torque out"
  generationTool="hand-written (fmu_build/common + fmu_build/ShaftLoad)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="ShaftLoad"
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
    modelIdentifier="ShaftLoad"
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
    <!-- index 2 --><ScalarVariable name="twist" valueReference="1" causality="output" variability="continuous" initial="calculated" description="Twist of the shaft, driving flange angle minus load angle (state, starts at twist_start)"><Real unit="rad"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="der(twist)" valueReference="2" causality="local" variability="continuous" description="Time derivative of the twist"><Real unit="rad/s" derivative="2"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="wL" valueReference="3" causality="output" variability="continuous" initial="calculated" description="Angular velocity of the load (state, starts at wL_start)"><Real unit="rad/s"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="der(wL)" valueReference="4" causality="local" variability="continuous" description="Angular acceleration of the load"><Real unit="rad/s2" derivative="4"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="w" valueReference="5" causality="input" variability="continuous" description="Speed of the driving flange"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="tau" valueReference="6" causality="output" variability="continuous" initial="calculated" description="Torque of the shaft on the driving flange, -c*twist"><Real unit="N.m"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="c" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Torsional stiffness of the output shaft"><Real unit="N.m/rad" start="10000" min="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="d" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Viscous friction of the load"><Real unit="N.m.s/rad" start="0.5" min="0"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="J" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Load inertia"><Real unit="kg.m2" start="0.1" min="0"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="TL" valueReference="10" causality="input" variability="continuous" description="Load torque opposing the rotation"><Real unit="N.m" start="40"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="twist_start" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="Initial twist of the shaft"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- index 13 --><ScalarVariable name="wL_start" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="Initial angular velocity of the load"><Real unit="rad/s" start="0"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/><Unknown index="4"/><Unknown index="7"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3"/><Unknown index="5"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/><Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
