<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="WmrController" guid="{e8ea374a-0c1e-5ca4-9bf7-5c646532f715}" description="The tracking controller of WmrTracking alone: the robot&apos;s state in, the torques, errors, reference and metrics out" version="0.1.0" license="MIT OR Apache-2.0" generationTool="wmr-tracking build.rs" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="WmrController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"/>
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
    <ScalarVariable name="controller" valueReference="1" description="Tracking controller" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ControllerKind" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="gains.k1" valueReference="2" description="Model-based gain k1 &gt; 0 (eq. 5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="gains.k2" valueReference="3" description="Model-based gain k2 &gt;= 1 (eq. 5)" causality="parameter" variability="fixed" initial="exact">
      <Real min="1.0" start="8.0"/>
    </ScalarVariable>
    <ScalarVariable name="gains.k3" valueReference="4" description="Model-based gain k3 &gt; 0 (eq. 5)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="gains.rho1" valueReference="5" description="Model-based gain rho1 &gt; 0 (eq. 17)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="gains.rho2" valueReference="6" description="Model-based gain rho2 &gt; 0 (eq. 17)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="backstepping.c1" valueReference="7" description="Backstepping gain Kx = Ky" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="backstepping.c2" valueReference="8" description="Backstepping heading gain" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.alpha1" valueReference="9" description="Sliding-mode linear gain of s1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.alpha2" valueReference="10" description="Sliding-mode linear gain of s2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.beta1" valueReference="11" description="Sliding-mode terminal gain of s1" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.beta2" valueReference="12" description="Sliding-mode terminal gain of s2" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.p1" valueReference="13" description="Sliding-mode exponent numerator p1" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="83.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.p2" valueReference="14" description="Sliding-mode exponent numerator p2" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="83.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.q1" valueReference="15" description="Sliding-mode exponent denominator q1" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="85.0"/>
    </ScalarVariable>
    <ScalarVariable name="sliding_mode.q2" valueReference="16" description="Sliding-mode exponent denominator q2" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="85.0"/>
    </ScalarVariable>
    <ScalarVariable name="limits.v_cm1" valueReference="17" description="Linear speed limit |v| &lt; v_cm1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="limits.v_cm2" valueReference="18" description="Inner linear speed threshold v_cm2 &lt; v_cm1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" start="1.3"/>
    </ScalarVariable>
    <ScalarVariable name="limits.w_cm1" valueReference="19" description="Angular speed limit |w| &lt; w_cm1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="limits.w_cm2" valueReference="20" description="Inner angular speed threshold w_cm2 &lt; w_cm1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="limits.tau1_max" valueReference="21" description="Torque limit of wheel 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="limits.tau2_max" valueReference="22" description="Torque limit of wheel 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0.0" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="robot.m" valueReference="23" description="Robot mass in the controller&apos;s model (its inverse dynamics)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="robot.J" valueReference="24" description="Robot yaw inertia in the controller&apos;s model (its inverse dynamics)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="5.4"/>
    </ScalarVariable>
    <ScalarVariable name="robot.l" valueReference="25" description="Half the wheel track in the controller&apos;s model (its inverse dynamics)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="robot.r" valueReference="26" description="Wheel radius in the controller&apos;s model (its inverse dynamics)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="sensors.position_resolution" valueReference="81" description="Resolution of the measured x and y (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="sensors.heading_resolution" valueReference="82" description="Resolution of the measured heading (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="sensors.speed_resolution" valueReference="83" description="Resolution of the measured speed v (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="sensors.turn_rate_resolution" valueReference="84" description="Resolution of the measured turn rate w (0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0.0" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.source" valueReference="27" description="Reference velocities from the parameters below, from the inputs or from reference.table" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ReferenceSource" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="reference.vd0" valueReference="28" description="Reference speed at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="reference.vd1" valueReference="29" description="Reference speed slope" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.wd0" valueReference="30" description="Reference turn rate at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="reference.wd1" valueReference="31" description="Reference turn rate slope" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.xd0" valueReference="32" description="Reference x at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.yd0" valueReference="33" description="Reference y at t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.thetad0" valueReference="34" description="Reference heading at t = 0 (from the y axis)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="-1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="reference.table" valueReference="85" description="Reference samples when reference.source = table: one row per line, t vd wd or t vd wd vd_dot wd_dot (piecewise cubic Hermite between them; PCHIP without the slopes)" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="step_size" valueReference="40" description="Fixed internal Euler step" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="settling_band" valueReference="41" description="Settling band as a fraction of the initial error, in (0, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.0" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="input.vd" valueReference="43" description="Reference speed when reference.source = inputs" causality="input" variability="continuous">
      <Real unit="m/s" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="input.wd" valueReference="44" description="Reference turn rate when reference.source = inputs" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="input.vd_dot" valueReference="45" description="Time derivative of input.vd" causality="input" variability="continuous">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="input.wd_dot" valueReference="46" description="Time derivative of input.wd" causality="input" variability="continuous">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="47" description="Measured robot x" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="48" description="Measured robot y" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="49" description="Measured robot heading (from the y axis)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="xd" valueReference="50" description="Reference x" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="yd" valueReference="51" description="Reference y" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="thetad" valueReference="52" description="Reference heading" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="vd" valueReference="53" description="Reference speed in use" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="wd" valueReference="54" description="Reference turn rate in use" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="xe" valueReference="55" description="Longitudinal tracking error (robot frame)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="ye" valueReference="56" description="Lateral tracking error (robot frame)" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="thetae" valueReference="57" description="Heading error, wrapped to (-pi, pi]" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="58" description="Measured robot speed" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="59" description="Measured robot turn rate" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="tau1" valueReference="60" description="Commanded torque of wheel 1" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau2" valueReference="61" description="Commanded torque of wheel 2" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.xe_max" valueReference="62" description="max |xe| so far" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.ye_max" valueReference="63" description="max |ye| so far" causality="output" variability="continuous">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.thetae_max" valueReference="64" description="max |thetae| so far" causality="output" variability="continuous">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.v_max" valueReference="65" description="max |v| so far" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.w_max" valueReference="66" description="max |w| so far" causality="output" variability="continuous">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.tau1_max" valueReference="67" description="max |tau1| so far" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.tau2_max" valueReference="68" description="max |tau2| so far" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.settling_time" valueReference="69" description="Settling time max(ts_xe, ts_ye, ts_thetae); the current time while unsettled" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.settling_time_xe" valueReference="70" description="Settling time of xe" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.settling_time_ye" valueReference="71" description="Settling time of ye" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.settling_time_thetae" valueReference="72" description="Settling time of thetae" causality="output" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="metrics.band_ratio" valueReference="73" description="max over xe, ye, thetae of |e| / band now (&lt;= 1 inside every band)" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="metrics.settled" valueReference="74" description="All three errors are inside their bands now" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="metrics.torque_limit_exceeded" valueReference="75" description="Some |tau_i| so far exceeded limits.tau_i_max" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="metrics.guard_steps" valueReference="76" description="Steps where the discrete-time velocity guard limited the acceleration" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies="42"/>
      <Unknown index="53" dependencies="43"/>
      <Unknown index="54" dependencies="46 47 48"/>
      <Unknown index="55" dependencies="46 47 48"/>
      <Unknown index="56" dependencies="48"/>
      <Unknown index="59" dependencies="42 43 44 45 46 47 48 57 58"/>
      <Unknown index="60" dependencies="42 43 44 45 46 47 48 57 58"/>
      <Unknown index="61" dependencies="46 47 48"/>
      <Unknown index="62" dependencies="46 47 48"/>
      <Unknown index="63" dependencies="48"/>
      <Unknown index="64" dependencies="57"/>
      <Unknown index="65" dependencies="58"/>
      <Unknown index="66" dependencies="42 43 44 45 46 47 48 57 58"/>
      <Unknown index="67" dependencies="42 43 44 45 46 47 48 57 58"/>
      <Unknown index="68" dependencies="46 47 48"/>
      <Unknown index="69" dependencies="46 47 48"/>
      <Unknown index="70" dependencies="46 47 48"/>
      <Unknown index="71" dependencies="48"/>
      <Unknown index="72" dependencies="46 47 48"/>
      <Unknown index="73" dependencies="46 47 48"/>
      <Unknown index="74" dependencies="42 43 44 45 46 47 48 57 58"/>
      <Unknown index="75" dependencies="42 43 44 45 46 47 48 57 58"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="49" dependencies="36" dependenciesKind="constant"/>
      <Unknown index="50" dependencies="37" dependenciesKind="constant"/>
      <Unknown index="51" dependencies="38" dependenciesKind="constant"/>
      <Unknown index="52" dependencies="31 32 33 39 42"/>
      <Unknown index="53" dependencies="31 34 35 39 43"/>
      <Unknown index="54" dependencies="36 37 46 47 48"/>
      <Unknown index="55" dependencies="36 37 46 47 48"/>
      <Unknown index="56" dependencies="38 48"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 42 43 44 45 46 47 48 57 58"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 42 43 44 45 46 47 48 57 58"/>
      <Unknown index="61" dependencies="36 37 46 47 48"/>
      <Unknown index="62" dependencies="36 37 46 47 48"/>
      <Unknown index="63" dependencies="38 48"/>
      <Unknown index="64" dependencies="57"/>
      <Unknown index="65" dependencies="58"/>
      <Unknown index="66" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 42 43 44 45 46 47 48 57 58"/>
      <Unknown index="67" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 42 43 44 45 46 47 48 57 58"/>
      <Unknown index="68" dependencies="36 37 38 41 46 47 48"/>
      <Unknown index="69" dependencies="36 37 41 46 47 48"/>
      <Unknown index="70" dependencies="36 37 41 46 47 48"/>
      <Unknown index="71" dependencies="38 41 48"/>
      <Unknown index="72" dependencies="36 37 38 41 46 47 48"/>
      <Unknown index="73" dependencies="36 37 38 41 46 47 48"/>
      <Unknown index="74" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 42 43 44 45 46 47 48 57 58"/>
      <Unknown index="75" dependencies="1 2 3 4 5 6 17 18 19 20 27 28 29 30 31 32 33 34 35 36 37 38 39 40 42 43 44 45 46 47 48 57 58"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
