<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="WmrPlant" instantiationToken="{9ced72a1-64b8-5e7d-8392-8cee73842a9a}" description="The robot of WmrTracking alone: the torques in, its state out" version="0.1.0" license="MIT OR Apache-2.0" generationTool="wmr-tracking build.rs" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="WmrPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="true" providesEvaluateDiscreteStates="true"/>
  <CoSimulation modelIdentifier="WmrPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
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
    <EnumerationType name="ControllerKind" description="Which tracking controller drives the robot">
      <Item name="backstepping" value="1" description="Kanayama kinematic backstepping with a deadbeat velocity servo"/>
      <Item name="sliding_mode" value="2" description="Fast terminal sliding mode with a deadbeat velocity servo"/>
      <Item name="model_based" value="3" description="The paper&apos;s model-based controller with velocity limits"/>
    </EnumerationType>
    <EnumerationType name="ReferenceSource" description="Where the reference velocities come from">
      <Item name="internal" value="1" description="vd = vd0 + vd1*t, wd = wd0 + wd1*t"/>
      <Item name="inputs" value="2" description="The inputs input.vd, input.wd and their derivatives"/>
      <Item name="table" value="3" description="Piecewise cubic Hermite through the samples of reference.table"/>
    </EnumerationType>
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
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="robot.m" valueReference="23" description="Mass of the simulated robot" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0.0" start="50.0"/>
    <Float64 name="robot.J" valueReference="24" description="Yaw inertia of the simulated robot" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="0.0" start="5.4"/>
    <Float64 name="robot.l" valueReference="25" description="Half the wheel track of the simulated robot" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="0.25"/>
    <Float64 name="robot.r" valueReference="26" description="Wheel radius of the simulated robot" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="0.1"/>
    <Float64 name="initial.x0" valueReference="35" description="Robot x at t = 0" causality="parameter" variability="fixed" initial="exact" unit="m" start="-0.5"/>
    <Float64 name="initial.y0" valueReference="36" description="Robot y at t = 0" causality="parameter" variability="fixed" initial="exact" unit="m" start="-0.5"/>
    <Float64 name="initial.theta0" valueReference="37" description="Robot heading at t = 0 (from the y axis)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="-0.7"/>
    <Float64 name="initial.v0" valueReference="38" description="Robot speed at t = 0" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="0.0"/>
    <Float64 name="initial.w0" valueReference="39" description="Robot turn rate at t = 0" causality="parameter" variability="fixed" initial="exact" unit="rad/s" displayUnit="deg/s" start="0.0"/>
    <Float64 name="step_size" valueReference="40" description="Fixed internal Euler step" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0" start="0.01"/>
    <Float64 name="x" valueReference="47" description="Robot x" causality="output" variability="continuous" unit="m"/>
    <Float64 name="y" valueReference="48" description="Robot y" causality="output" variability="continuous" unit="m"/>
    <Float64 name="theta" valueReference="49" description="Robot heading (from the y axis)" causality="output" variability="continuous" unit="rad" displayUnit="deg"/>
    <Float64 name="v" valueReference="58" description="Robot speed" causality="output" variability="continuous" unit="m/s"/>
    <Float64 name="w" valueReference="59" description="Robot turn rate" causality="output" variability="continuous" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="tau1" valueReference="60" description="Torque applied to wheel 1" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="tau2" valueReference="61" description="Torque applied to wheel 2" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="der(x)" valueReference="90" description="Rate of x: -v sin(theta)" causality="local" variability="continuous" unit="m/s" derivative="47"/>
    <Float64 name="der(y)" valueReference="91" description="Rate of y: v cos(theta)" causality="local" variability="continuous" unit="m/s" derivative="48"/>
    <Float64 name="der(theta)" valueReference="92" description="Rate of theta: w" causality="local" variability="continuous" unit="rad/s" displayUnit="deg/s" derivative="49"/>
    <Float64 name="der(v)" valueReference="93" description="Rate of v: (tau1 + tau2) / (m r) of the simulated robot" causality="local" variability="continuous" unit="m/s2" derivative="58"/>
    <Float64 name="der(w)" valueReference="94" description="Rate of w: (tau1 - tau2) l / (J r) of the simulated robot" causality="local" variability="continuous" unit="rad/s2" displayUnit="deg/s2" derivative="59"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="47" dependencies=""/>
    <Output valueReference="48" dependencies=""/>
    <Output valueReference="49" dependencies=""/>
    <Output valueReference="58" dependencies=""/>
    <Output valueReference="59" dependencies=""/>
    <ContinuousStateDerivative valueReference="90" dependencies="49 58"/>
    <ContinuousStateDerivative valueReference="91" dependencies="49 58"/>
    <ContinuousStateDerivative valueReference="92" dependencies="59"/>
    <ContinuousStateDerivative valueReference="93" dependencies="60 61"/>
    <ContinuousStateDerivative valueReference="94" dependencies="60 61"/>
    <InitialUnknown valueReference="47" dependencies="35" dependenciesKind="constant"/>
    <InitialUnknown valueReference="48" dependencies="36" dependenciesKind="constant"/>
    <InitialUnknown valueReference="49" dependencies="37" dependenciesKind="constant"/>
    <InitialUnknown valueReference="58" dependencies="38" dependenciesKind="constant"/>
    <InitialUnknown valueReference="59" dependencies="39" dependenciesKind="constant"/>
    <InitialUnknown valueReference="90" dependencies="37 38"/>
    <InitialUnknown valueReference="91" dependencies="37 38"/>
    <InitialUnknown valueReference="92" dependencies="39"/>
    <InitialUnknown valueReference="93" dependencies="23 26 60 61"/>
    <InitialUnknown valueReference="94" dependencies="24 25 26 60 61"/>
  </ModelStructure>
</fmiModelDescription>
