<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SpeedController"
  guid="{a3c9e512-7d04-4b8f-b6e2-2388099c6c13}"
  description="PI speed controller with output limit and clamping anti-windup: U = min(max(kp (wRef - w) + ki xi, Umin), Umax), xi' = wRef - w except while clamped"
  generationTool="hand-written (fmu_build/common + fmu_build/SpeedController)"
  variableNamingConvention="structured"
  numberOfEventIndicators="3">

  <ModelExchange
    modelIdentifier="SpeedController"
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
    modelIdentifier="SpeedController"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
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
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="V.s/rad"><BaseUnit kg="1" m="2" s="-2" A="-1" rad="-1"/></Unit>
    <Unit name="V/rad"><BaseUnit kg="1" m="2" s="-3" A="-1" rad="-1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="events (none in this model)"/>
    <Category name="logStatusError" description="refused calls and solver failures"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="0.5" stepSize="1e-4"/>

  <ModelVariables>
    <!-- index 1 --><ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Time"><Real unit="s"/></ScalarVariable>
    <!-- index 2 --><ScalarVariable name="xi" valueReference="1" causality="output" variability="continuous" initial="calculated" description="Integral of the speed error (state, starts at xi_start)"><Real unit="rad"/></ScalarVariable>
    <!-- index 3 --><ScalarVariable name="der(xi)" valueReference="2" causality="local" variability="continuous" description="wRef - w, or 0 while the output is clamped at a limit"><Real unit="rad/s" derivative="2"/></ScalarVariable>
    <!-- index 4 --><ScalarVariable name="wRef" valueReference="3" causality="input" variability="continuous" description="Speed set-point"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 5 --><ScalarVariable name="w" valueReference="4" causality="input" variability="continuous" description="Measured speed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- index 6 --><ScalarVariable name="U" valueReference="5" causality="output" variability="continuous" initial="calculated" description="Voltage command, kp (wRef - w) + ki xi limited to [Umin, Umax]"><Real unit="V"/></ScalarVariable>
    <!-- index 7 --><ScalarVariable name="kp" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Proportional gain"><Real unit="V.s/rad" start="2" min="0"/></ScalarVariable>
    <!-- index 8 --><ScalarVariable name="ki" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="Integral gain"><Real unit="V/rad" start="40" min="0"/></ScalarVariable>
    <!-- index 9 --><ScalarVariable name="Umax" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="Upper output limit"><Real unit="V" start="150"/></ScalarVariable>
    <!-- index 10 --><ScalarVariable name="Umin" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="Lower output limit (below Umax)"><Real unit="V" start="-150"/></ScalarVariable>
    <!-- index 11 --><ScalarVariable name="xi_start" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="Initial integral of the speed error"><Real unit="rad" start="0"/></ScalarVariable>
    <!-- index 12 --><ScalarVariable name="limited" valueReference="11" causality="output" variability="continuous" initial="calculated" description="+1 / -1 while the unlimited command is above Umax / below Umin, else 0"><Real unit="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/><Unknown index="6" dependencies="2 4 5" dependenciesKind="dependent dependent dependent"/><Unknown index="12" dependencies="2 4 5" dependenciesKind="dependent dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="2 4 5" dependenciesKind="dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/><Unknown index="3"/><Unknown index="6"/><Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
