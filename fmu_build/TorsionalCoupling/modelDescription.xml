<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="TorsionalCoupling"
  guid="{5f0b2d6e-8c41-4a7d-9e13-2388099c6c12}"
  description="Two-port torsional shaft or flexible coupling, speeds in, torques out: twist' = w1 - w2, tau1 = -(c twist + d (w1 - w2)), tau2 = -tau1"
  generationTool="hand-written (fmu_build/common + fmu_build/TorsionalCoupling)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <ModelExchange
    modelIdentifier="TorsionalCoupling"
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
    </SourceFiles>
  </ModelExchange>

  <CoSimulation
    modelIdentifier="TorsionalCoupling"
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
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="events (none in this model)"/>
    <Category name="logStatusError" description="refused calls and solver failures"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="0.1" stepSize="1e-5"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Time"><Real unit="s"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="twist" valueReference="1" causality="output" variability="continuous" initial="calculated" description="Twist, angle of end 1 minus angle of end 2 (state, starts at twist_start)"><Real unit="rad"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="der(twist)" valueReference="2" causality="local" variability="continuous" description="Time derivative of the twist, w1 - w2"><Real unit="rad/s" derivative="2"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="w1" valueReference="3" causality="input" variability="continuous" description="Speed of the body at end 1"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="w2" valueReference="4" causality="input" variability="continuous" description="Speed of the body at end 2"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="tau1" valueReference="5" causality="output" variability="continuous" initial="calculated" description="Torque of the coupling on the body at end 1, -(c twist + d (w1 - w2))"><Real unit="N.m"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="tau2" valueReference="6" causality="output" variability="continuous" initial="calculated" description="Torque of the coupling on the body at end 2, c twist + d (w1 - w2)"><Real unit="N.m"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="c" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Torsional stiffness"><Real unit="N.m/rad" start="10000" min="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="d" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Torsional damping (across the coupling)"><Real unit="N.m.s/rad" start="1" min="0"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="twist_start" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Initial twist"><Real unit="rad" start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/><Unknown index="6" dependencies="2 4 5" dependenciesKind="dependent dependent dependent"/><Unknown index="7" dependencies="2 4 5" dependenciesKind="dependent dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="4 5" dependenciesKind="dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/><Unknown index="3"/><Unknown index="6"/><Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
