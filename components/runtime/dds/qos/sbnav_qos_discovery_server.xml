<?xml version="1.0" encoding="UTF-8" ?>
<!-- sbnav QoS profiles for networks without multicast, through a Fast DDS discovery server
     (Fast DDS 2.9, docs/discovery.md). Every participant is a discovery-server CLIENT: it
     announces itself to the server only, learns the other participants and endpoints from it,
     then exchanges data with them directly (peer to peer, UDPv4). Use it with
     SBNAV_QOS_FILE=components/runtime/dds/qos/sbnav_qos_discovery_server.xml after putting the
     server's address and port in the RemoteServer locator below (127.0.0.1:11811 here: one
     host), and run the server with the profile sbnav_discovery_server of this file:

       fast-discovery-server -i 0 -l ADDRESS -p PORT \
         -x sbnav_discovery_server@components/runtime/dds/qos/sbnav_qos_discovery_server.xml

     The prefix is the one `fast-discovery-server -i 0` takes (server id 0); with -i N its
     third byte is N. UDPv4 only, no SHM: the data of two processes on one host goes through
     loopback (slower than SHM, the price of one profile for every host), and two network
     namespaces sharing /dev/shm cannot bypass the network (test netns.discovery_server).
     ROS_DISCOVERY_SERVER is ignored with this file (a CLIENT profile has priority over it);
     with the default profiles it would turn every participant into a client too (see
     docs/discovery.md). The writer and reader profiles are the default file's. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>sbnav_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="sbnav_participant">
      <rtps>
        <userTransports>
          <transport_id>sbnav_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4><address>127.0.0.1</address><port>11811</port></udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <!-- How often a client without a server pings it again (default 450 ms). -->
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>10</sec></leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- The server (fast-discovery-server -x sbnav_discovery_server@THIS_FILE): UDPv4 only,
         so that it leaves no shared memory behind either; -i, -l and -p set its prefix and
         listening locator. -->
    <participant profile_name="sbnav_discovery_server">
      <rtps>
        <userTransports>
          <transport_id>sbnav_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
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
