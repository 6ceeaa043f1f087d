<?xml version="1.0" encoding="UTF-8" ?>
<!-- sbnav QoS profiles (Fast DDS 2.9). Loaded by sbnav::rt::load_profiles(), or by Fast DDS
     itself through FASTRTPS_DEFAULT_PROFILES_FILE. Every reliable stream is lossless:
     KEEP_ALL history with bounded resources, so a slow reader blocks the writer (back-pressure)
     instead of losing samples. Data-sharing is off: it lost samples silently with Debian's
     stock library (see the DDS issue), and SHM without it was faster anyway. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- A 4096-message port queue: a simulator publishes bursts of ~1500 samples between two
         output instants, and the default 512 overflowed, leaving reliability to recover the
         dropped samples only at the next heartbeat. UDPv4 stays for discovery and other hosts. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>sbnav_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>4096</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>sbnav_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="sbnav_participant">
      <rtps>
        <userTransports>
          <transport_id>sbnav_shm</transport_id>
          <transport_id>sbnav_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="sbnav_reliable_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- Frequent heartbeats: a full KEEP_ALL history frees as soon as readers acknowledge. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>

    <!-- Transient-local writers: Health (rt/sbnav/health) and the player's channels recorded
         as transient-local. The last 32 samples per writer, so a reader that matches late (the
         recorder, a monitor started after the components) still gets a component's first
         messages; volatile, those were lost to discovery. KEEP_LAST, because Fast DDS 2.9 never
         removes acknowledged samples from a transient-local writer's history: KEEP_ALL would
         block the writer for good once max_samples were written. Health is a state (the newest
         wins), and 32 samples are 32 s at the usual 1 Hz, far more than discovery takes. -->
    <data_writer profile_name="sbnav_transient_local_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>32</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
          <allocated_samples>32</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>

    <data_reader profile_name="sbnav_reliable_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8192</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <!-- Transient-local readers: the topics whose last samples a late reader must get from a
         live writer (rt/sbnav/*/sound_speed: an estimator started or restarted after the CTD
         cast was published). A volatile reader gets nothing of a writer's history. -->
    <data_reader profile_name="sbnav_transient_local_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8192</max_samples_per_instance>
          <allocated_samples>32</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
