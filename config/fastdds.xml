<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The Fast DDS profile the converter applies to itself when you have set none
  (FASTRTPS_DEFAULT_PROFILES_FILE, FASTDDS_BUILTIN_TRANSPORTS and RMW_IMPLEMENTATION unset,
  no DEFAULT_FASTRTPS_PROFILES.xml in the working directory): docs/reliability.md.

  It is Fast DDS's built-in pair of transports, shared memory and UDPv4, with one change:
  the converter's shared-memory port (the queue through which every message from a process
  on this machine reaches it) holds 8192 messages instead of 512. A flooded input fills 512
  in a few tens of milliseconds whenever the node's receive thread waits for a CPU; the
  port then drops whatever arrives, and a reliable message dropped there, such as a
  `ros2 param` request, is only sent again on its writer's next heartbeat, up to 3 s later.

  To use a profile of your own, point FASTRTPS_DEFAULT_PROFILES_FILE at it (this file is a
  starting point); to run with Fast DDS's own transports, set FASTDDS_BUILTIN_TRANSPORTS
  to DEFAULT.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>rot_convert_shm</transport_id>
      <type>SHM</type>
      <port_queue_capacity>8192</port_queue_capacity>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>rot_convert_udpv4</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="rot_convert_converter" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>rot_convert_shm</transport_id>
        <transport_id>rot_convert_udpv4</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
