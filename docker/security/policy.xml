<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 policy of the node graph (docker/compose.yaml): one enclave per node, and what each may
     publish and subscribe. Only the controller may publish cmd/fins; only the plant (or a vehicle
     driver given its enclave) the state topics; only the reference node the references. Relative
     names are under the profile's namespace (/auv); `clock` is the lockstep graph's /auv/clock.
     docker/security/keystore.sh turns it into a keystore (`ros2 security generate_artifacts`). -->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/auv/plant_sim">
      <profiles>
        <profile ns="/auv" node="plant_sim">
          <!-- every rclpy node: its log, parameter events and services, type descriptions -->
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
          <topics publish="ALLOW">
            <topic>state/attitude</topic>
            <topic>state/depth</topic>
            <topic>state/fins</topic>
            <topic>sim/true_state</topic>
            <topic>clock</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>cmd/fins</topic>
            <topic>controller/status</topic>
            <topic>reference/*</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/auv/reference">
      <profiles>
        <profile ns="/auv" node="reference">
          <!-- every rclpy node: its log, parameter events and services, type descriptions -->
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
          <topics publish="ALLOW">
            <topic>reference/*</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>cmd/fins</topic>
            <topic>clock</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/auv/controller">
      <profiles>
        <profile ns="/auv" node="controller">
          <!-- every rclpy node: its log, parameter events and services, type descriptions -->
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
          <topics publish="ALLOW">
            <topic>cmd/fins</topic>
            <topic>controller/status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>state/attitude</topic>
            <topic>state/depth</topic>
            <topic>state/fins</topic>
            <topic>sim/true_state</topic>
            <topic>reference/*</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/auv/recorder">
      <profiles>
        <profile ns="/" node="recorder">
          <!-- every rclpy node: its log, parameter events and services, type descriptions -->
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/get_type_description</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
          </services>
          <topics subscribe="ALLOW">
            <topic>/*</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
