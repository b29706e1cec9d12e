<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="WmrPlant" guid="{e645d6e6-6f31-5fcd-aec4-2f21c83e63a5}" description="The robot of WmrTracking alone: the torques in, its state out" version="0.1.0" license="MIT OR Apache-2.0" generationTool="wmr-tracking build.rs" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="WmrPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true" completedIntegratorStepNotNeeded="false"/>
  <CoSimulation modelIdentifier="WmrPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="ControllerKind" description="Which tracking controller drives the robot">
      <Enumeration>
        <Item name="backstepping" value="1" description="Kanayama kinematic backstepping with a deadbeat velocity servo"/>
        <Item name="sliding_mode" value="2" description="Fast terminal sliding mode with a deadbeat velocity servo"/>
        <Item name="model_based" value="3" description="The paper&apos;s model-based controller with velocity limits"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ReferenceSource" description="Where the reference velocities come from">
      <Enumeration>
        <Item name="internal" value="1" description="vd = vd0 + vd1*t, wd = wd0 + wd1*t"/>
        <Item name="inputs" value="2" description="The inputs input.vd, input.wd and their derivatives"/>
        <Item name="table" value="3" description="Piecewise cubic Hermite through the samples of reference.table"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded steps (divergence)"/>
    <Category name="logStatusError" description="Errors: bad calls, bad values, call-sequence violations"/>
    <Category name="logStatusFatal" description="Fatal errors (an internal panic)"/>
    <Category name="logEvents" description="Lifecycle events: instantiation, initialisation, reset, termination"/>
    <Category name="logCalls" description="Every FMI function call"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="80.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="robot.m" valueReference="23" description="Mass of the simulated robot" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="robot.J" valueReference="24" description="Yaw inertia of the simulated robot" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="5.4"/>
    </ScalarVariable>
    <ScalarVariable name="robot.l" valueReference="25" description="Half the wheel track of the simulated robot" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="robot.r" valueReference="26" description="Wheel radius of the simulated robot" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="initial.x0" valueReference="35" description="Robot x at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.5"/>
    </ScalarVariable>
    <ScalarVariable name="initial.y0" valueReference="36" description="Robot y at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.5"/>
    </ScalarVariable>
    <ScalarVariable name="initial.theta0" valueReference="37" description="Robot heading at t = 0 (from the y axis)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="-0.7"/>
    </ScalarVariable>
    <ScalarVariable name="initial.v0" valueReference="38" description="Robot speed at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="initial.w0" valueReference="39" description="Robot turn rate at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="step_size" valueReference="40" description="Fixed internal Euler step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="47" description="Robot x" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="48" description="Robot y" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="49" description="Robot heading (from the y axis)" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="58" description="Robot speed" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="59" description="Robot turn rate" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="tau1" valueReference="60" description="Torque applied to wheel 1" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="tau2" valueReference="61" description="Torque applied to wheel 2" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="90" description="Rate of x: -v sin(theta)" causality="local" variability="continuous">
      <Real unit="m/s" derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="91" description="Rate of y: v cos(theta)" causality="local" variability="continuous">
      <Real unit="m/s" derivative="12"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta)" valueReference="92" description="Rate of theta: w" causality="local" variability="continuous">
      <Real unit="rad/s" derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="93" description="Rate of v: (tau1 + tau2) / (m r) of the simulated robot" causality="local" variability="continuous">
      <Real unit="m/s2" derivative="14"/>
    </ScalarVariable>
    <ScalarVariable name="der(w)" valueReference="94" description="Rate of w: (tau1 - tau2) l / (J r) of the simulated robot" causality="local" variability="continuous">
      <Real unit="rad/s2" derivative="15"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="18" dependencies="13 14"/>
      <Unknown index="19" dependencies="13 14"/>
      <Unknown index="20" dependencies="15"/>
      <Unknown index="21" dependencies="16 17"/>
      <Unknown index="22" dependencies="16 17"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="11" dependencies="5" dependenciesKind="constant"/>
      <Unknown index="12" dependencies="6" dependenciesKind="constant"/>
      <Unknown index="13" dependencies="7" dependenciesKind="constant"/>
      <Unknown index="14" dependencies="8" dependenciesKind="constant"/>
      <Unknown index="15" dependencies="9" dependenciesKind="constant"/>
      <Unknown index="18" dependencies="7 8"/>
      <Unknown index="19" dependencies="7 8"/>
      <Unknown index="20" dependencies="9"/>
      <Unknown index="21" dependencies="1 4 16 17"/>
      <Unknown index="22" dependencies="2 3 4 16 17"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
