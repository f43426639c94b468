<?xml version="1.0" encoding="UTF-8"?>
<!--
  The `local` profile (DESIGN.md §5): every process on one machine, the default of a deployment and what the
  tests use. Data goes over UDP on 127.0.0.1 (participant profile tt_local; tt_local_shm adds shared memory,
  see the note at tt_local for why it is not the default); no packet of ours,
  discovery included, leaves on any other interface, so a test run never disturbs (or is disturbed by) a rig
  network, and it works inside a network namespace that has nothing but `lo`.

  Use: tt::dds reads it through the options profile-file and profile (or TT_DDS_PROFILE_FILE / TT_DDS_PROFILE, or Fast DDS's
  own FASTRTPS_DEFAULT_PROFILES_FILE). The participant profile is "tt_local".

  Every topic of DESIGN.md §2 has a data_writer and a data_reader profile named after the topic
  (tt::topics::k*); tt::dds looks them up by that name, so QoS lives here and not in code. Another profile file
  (multihost, secure) must define the same per-topic profiles (copy this block) with its own participant.

  Compatibility rules kept by the per-topic pairs below (offered by the writer vs requested by the reader):
  reliability reliable >= requested, durability transient-local >= requested, offered deadline <= requested,
  offered liveliness lease <= requested. A reader with no profile of its own (e.g. a generic echo tool using
  default QoS: best effort, volatile, no deadline) still matches every writer here.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- Shared memory: the fast path between processes of one host (Fast DDS picks it over UDP for local
           peers). Its files are /dev/shm/fastrtps_*; `fastdds shm clean` removes those of dead processes. -->
      <transport_descriptor>
        <transport_id>tt_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <!-- UDPv4 bound to loopback only: discovery (SHM carries no discovery locators we announce) and the
           fallback for anything SHM cannot carry. The whitelist keeps Fast DDS from opening sockets on, or
           announcing locators of, any other interface. -->
      <transport_descriptor>
        <transport_id>tt_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Initial peers without a port expand to the unicast discovery ports of participant ids
             0..maxInitialPeersRange-1. The default (4) is too few for planner, IK, twin, recorder, ttctl and
             tests on one host: participants beyond it would never be discovered. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <!-- tt_local carries data over UDPv4 on 127.0.0.1 only, not shared memory. Measured here (main job, sim
         time): loop latency setpoint -> command -> state p50 318 us over UDP loopback against 322 us with SHM,
         because the loop's time goes into the processes, not the transport. And with SHM, a peer killed with
         SIGKILL (a dead tt-ik, in the failure tests) leaves its port holding buffers: writers then log "SHM
         Buffer is being invalidated" and lose samples until reliable repair, which stalled the sim-time loop
         for seconds. tt_local_shm (below) adds the SHM transport for those who want it. -->
    <participant profile_name="tt_local" is_default_profile="true">
      <rtps>
        <name>tt</name>
        <!-- Builtin transports would add UDPv4 on every interface (and multicast discovery); only ours. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- A killed peer is dropped after 3 s instead of the default 20 s, so the others (and a test)
                 notice it in good time; announcements every second keep healthy peers well inside that. -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Multicast discovery is out: `lo` does not carry multicast (in a bare network namespace there is no
               route to 239.255.0.1 at all) and on a real host it would leave on the default interface. Setting
               an explicit metatraffic unicast list and initial peers, with no multicast list, makes Fast DDS
               discover purely by unicast on 127.0.0.1 (ports from the domain id and participant id). -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
    <!-- The same as tt_local with shared memory first (Fast DDS prefers it between processes of one host). -->
    <participant profile_name="tt_local_shm">
      <rtps>
        <name>tt</name>
        <!-- Builtin transports would add UDPv4 on every interface (and multicast discovery); only ours. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_shm</transport_id>
          <transport_id>tt_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- A killed peer is dropped after 3 s instead of the default 20 s, so the others (and a test)
                 notice it in good time; announcements every second keep healthy peers well inside that. -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Multicast discovery is out: `lo` does not carry multicast (in a bare network namespace there is no
               route to 239.255.0.1 at all) and on a real host it would leave on the default interface. Setting
               an explicit metatraffic unicast list and initial peers, with no multicast list, makes Fast DDS
               discover purely by unicast on 127.0.0.1 (ports from the domain id and participant id). -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- ===================== per-topic QoS (DESIGN.md §2) ===================== -->

    <!-- tt/rig/description: written once; a late joiner must get the last one (transient local, keep last 1). -->
    <data_writer profile_name="tt/rig/description">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/rig/description">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- tt/plan/goal: every goal must arrive; a client waits for the planner to match before writing
         (volatile: a goal nobody heard is not replayed to a planner that starts later). -->
    <data_writer profile_name="tt/plan/goal">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/plan/goal">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- tt/plan/goal_status: keyed by goal_id, the latest status of each goal kept for late joiners.
         Resource limits: the default of 10 instances would make the planner's 11th goal fail to publish. -->
    <data_writer profile_name="tt/plan/goal_status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/plan/goal_status">
      <topic>
        <!-- Depth 8 per goal: a reader that is slow for a moment still sees accepted -> executing -> done. -->
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>1024</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- Streams at the control rate (setpoint, command, state): reliable keep-last, so a stalled reader loses the
         oldest samples instead of blocking the writer's control loop; deep enough (sim-time lockstep, replay)
         that a healthy reader loses none. Deadline: the writer offers a sample every 50 ms, a reader requests one
         every 100 ms and gets a requested-deadline-missed status when its peer goes quiet (DESIGN.md §2). -->
    <data_writer profile_name="tt/plan/setpoint">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/plan/setpoint">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- tt/ik/command: as the setpoint, plus a lifespan: a command older than 200 ms is dropped, never applied
         late (the rig's own command timeout then holds it). -->
    <data_writer profile_name="tt/ik/command">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
        <lifespan><duration><sec>0</sec><nanosec>200000000</nanosec></duration></lifespan>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/ik/command">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <data_writer profile_name="tt/rig/state">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/rig/state">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>100000000</nanosec></period></deadline>
      </qos>
    </data_reader>

    <!-- tt/ik/status: one per setpoint; reliable so a rejection is never lost. -->
    <data_writer profile_name="tt/ik/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/ik/status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- tt/rig/control: enable, disable, e-stop, reset; each one matters. -->
    <data_writer profile_name="tt/rig/control">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/rig/control">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- tt/twin/truth: for plots and checks; best effort so it never slows the twin. -->
    <data_writer profile_name="tt/twin/truth">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="tt/twin/truth">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>

    <!-- tt/monitor/alarm: raised / cleared events; the last 32 kept for late joiners (a view opened after a fault
         still shows it standing). -->
    <data_writer profile_name="tt/monitor/alarm">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="tt/monitor/alarm">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>

    <!-- tt/health: automatic liveliness; a reader learns within 2 s that a process died (its participant stops
         asserting). Writer lease 1 s <= reader 2 s, as matching requires. -->
    <data_writer profile_name="tt/health">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>500000000</nanosec></announcement_period>
        </liveliness>
      </qos>
      <!-- Heartbeats every 100 ms (Fast DDS's default is 3 s): a lost sample of a reliable stream is repaired
           within a few control periods' worth of time instead of stalling a sim-time loop for seconds. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="tt/health">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>2</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>
  </profiles>
</dds>
