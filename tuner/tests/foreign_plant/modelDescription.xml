<?xml version="1.0" encoding="UTF-8"?>
<!-- A plant written apart from the project, for the tuner's co-simulation tests: heavier than
     WmrPlant, with first-order motor lag, its own variable names and its own internal step. -->
<fmiModelDescription fmiVersion="2.0" modelName="HeavyLagPlant"
    guid="{4d1c7a52-98e3-4f0b-a6d2-5e3b9c0f7a11}" variableNamingConvention="flat"
    numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="HeavyLagPlant" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0.0" stopTime="80.0" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="torque_left" valueReference="0" causality="input" variability="continuous"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="torque_right" valueReference="1" causality="input" variability="continuous"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="pos_x" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="-0.5"/></ScalarVariable>
    <ScalarVariable name="pos_y" valueReference="3" causality="output" variability="continuous" initial="exact"><Real start="-0.5"/></ScalarVariable>
    <ScalarVariable name="heading" valueReference="4" causality="output" variability="continuous" initial="exact"><Real start="-0.7"/></ScalarVariable>
    <ScalarVariable name="speed" valueReference="5" causality="output" variability="continuous" initial="exact"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="yaw_rate" valueReference="6" causality="output" variability="continuous" initial="exact"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="mass" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Real start="80.0"/></ScalarVariable>
    <ScalarVariable name="inertia" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Real start="8.0"/></ScalarVariable>
    <ScalarVariable name="half_track" valueReference="9" causality="parameter" variability="fixed" initial="exact"><Real start="0.25"/></ScalarVariable>
    <ScalarVariable name="wheel_radius" valueReference="10" causality="parameter" variability="fixed" initial="exact"><Real start="0.1"/></ScalarVariable>
    <ScalarVariable name="motor_lag" valueReference="11" causality="parameter" variability="fixed" initial="exact"><Real start="0.05"/></ScalarVariable>
    <ScalarVariable name="x_start" valueReference="12" causality="parameter" variability="fixed" initial="exact"><Real start="-0.5"/></ScalarVariable>
    <ScalarVariable name="y_start" valueReference="13" causality="parameter" variability="fixed" initial="exact"><Real start="-0.5"/></ScalarVariable>
    <ScalarVariable name="heading_start" valueReference="14" causality="parameter" variability="fixed" initial="exact"><Real start="-0.7"/></ScalarVariable>
    <ScalarVariable name="substeps" valueReference="15" causality="parameter" variability="fixed" initial="exact"><Integer start="4"/></ScalarVariable>
    <ScalarVariable name="applied_left" valueReference="16" causality="local" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="applied_right" valueReference="17" causality="local" variability="continuous"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
