<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile the regression replay gives the graph's processes (tests/regression/replay.py).
  The sample streams are reliable keep-all; with Fast DDS's default resource limits a writer
  buffers thousands of messages, so `play rate_factor:=0` runs far ahead of the friction nodes
  and its /clock with it. Two messages per writer and reader make the back-pressure reach the
  player: /clock then stays within a few batches of the estimates, whatever the machine's speed.
  Nothing is dropped: a full keep-all writer blocks (up to max_blocking_time) instead.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <publisher profile_name="/friction_wheel/samples">
      <qos><reliability><max_blocking_time><sec>60</sec></max_blocking_time></reliability></qos>
      <topic><resourceLimitsQos><max_samples>2</max_samples><max_instances>1</max_instances><max_samples_per_instance>2</max_samples_per_instance></resourceLimitsQos></topic>
    </publisher>
    <subscriber profile_name="/friction_wheel/samples">
      <topic><resourceLimitsQos><max_samples>2</max_samples><max_instances>1</max_instances><max_samples_per_instance>2</max_samples_per_instance></resourceLimitsQos></topic>
    </subscriber>
    <publisher profile_name="/friction_wheel/compensated">
      <qos><reliability><max_blocking_time><sec>60</sec></max_blocking_time></reliability></qos>
      <topic><resourceLimitsQos><max_samples>2</max_samples><max_instances>1</max_instances><max_samples_per_instance>2</max_samples_per_instance></resourceLimitsQos></topic>
    </publisher>
    <subscriber profile_name="/friction_wheel/compensated">
      <topic><resourceLimitsQos><max_samples>2</max_samples><max_instances>1</max_instances><max_samples_per_instance>2</max_samples_per_instance></resourceLimitsQos></topic>
    </subscriber>
    <publisher profile_name="/friction/estimate">
      <qos><reliability><max_blocking_time><sec>60</sec></max_blocking_time></reliability></qos>
      <topic><resourceLimitsQos><max_samples>2</max_samples><max_instances>1</max_instances><max_samples_per_instance>2</max_samples_per_instance></resourceLimitsQos></topic>
    </publisher>
    <subscriber profile_name="/friction/estimate">
      <topic><resourceLimitsQos><max_samples>2</max_samples><max_instances>1</max_instances><max_samples_per_instance>2</max_samples_per_instance></resourceLimitsQos></topic>
    </subscriber>
  </profiles>
</dds>
