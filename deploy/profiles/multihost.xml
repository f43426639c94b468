<?xml version="1.0" encoding="UTF-8"?>
<!--
  The `multihost` profile (DESIGN.md §5, issue 7): processes on several machines of a rig network, discovering
  each other through Fast DDS Discovery Servers instead of multicast or fixed peer lists.

  Roles (participant profiles below):
    tt_multihost        CLIENT of both discovery servers: every service (tt-twin, tt-bridge, tt-ik, tt-planner,
                        tt-mission, ttctl goal/rig). A client learns only about the endpoints it can match, so a
                        server does not flood every host with every participant.
    tt_multihost_super  SUPER_CLIENT: receives all discovery data the servers hold, for tools that must see every
                        topic (tt-record, `ttctl echo`, the topic list of ttctl echo).
    tt_ds_primary,      the two discovery servers (`fastdds discovery -x tt_ds_primary@FILE`, see
    tt_ds_backup        deploy/multihost/README.md). They know each other, so both hold the whole graph and
                        either one alone keeps discovery working for participants that start later.
  Discovery servers carry discovery only; user data goes peer to peer over UDP unicast to the locators each
  participant announces.

  Addresses: the values in this file are those of the example network in deploy/multihost/hosts.json, as the
  host `rig` sees it. They are placeholders: tt-launch (--host, --render) writes one copy per host with that
  host's interface addresses (the transport whitelist and the clients' own metatraffic locator) and the
  servers' addresses and GUID prefixes from hosts.json. Ports: the servers listen on the given port
  (11811, the Fast DDS default); clients use the standard RTPS ports of their domain id.

  Transport: UDPv4 only, on the whitelisted interface addresses only. No shared memory (processes on one host
  still talk over UDP on the host's address; in the namespaced test SHM would even cross "hosts", since
  /dev/shm is shared) and no builtin transports (they would open UDP on every interface, loopback and the
  default route included). Fast DDS 2.9 whitelists by address; "named interfaces" means the addresses the
  host's entry in hosts.json names.

  Use: tt-launch sets FASTRTPS_DEFAULT_PROFILES_FILE and TT_DDS_PROFILE_FILE to this file and TT_DDS_PROFILE
  to the deployment's profile; a tool takes the options profile-file FILE and profile tt_multihost_super
  (or TT_DDS_PROFILE_FILE / TT_DDS_PROFILE).

  The per-topic QoS block (data_writer / data_reader named after each topic) is a copy of local.xml's: QoS is
  the same on one host and across hosts. Keep the two in step.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDPv4 on this host's rig-network address(es) only: Fast DDS opens no socket on, and announces no
           locator of, any other interface. tt-launch replaces the address list per host. -->
      <transport_descriptor>
        <transport_id>tt_udp_rig_network</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>10.231.0.10</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <!-- A service: CLIENT of both servers. -->
    <participant profile_name="tt_multihost" is_default_profile="true">
      <rtps>
        <name>tt</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_udp_rig_network</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <!-- Both servers: a client registers with each, so losing one loses nothing. The prefix is the
                 server's GUID prefix (fastdds discovery's convention: 44.53.<id>.5f.45.50.52.4f.53.49.4d.41,
                 "DS<id>_EPROSIMA"); the locator is where the server listens. -->
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.231.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
              <RemoteServer prefix="44.53.01.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.231.0.2</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <!-- How often a client pings a server it has not yet heard from (Fast DDS default 450 ms): a client
                 that starts before its servers, or whose link comes back, re-registers within a quarter second. -->
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <!-- As in local.xml: a peer that vanishes (dead process, cut link) is dropped after 3 s instead of
                 20 s; announcements every second keep healthy peers well inside that. -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <!-- Where this participant receives discovery traffic: this host's address (port from the domain and
               participant id). Explicit, so no multicast locator is announced. tt-launch sets it per host. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.231.0.10</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <!-- A tool that must see every topic (tt-record, ttctl echo): SUPER_CLIENT, otherwise as tt_multihost. -->
    <participant profile_name="tt_multihost_super">
      <rtps>
        <name>tt-super</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_udp_rig_network</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SUPER_CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.231.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
              <RemoteServer prefix="44.53.01.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.231.0.2</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.231.0.10</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <!-- The primary discovery server. Its GUID prefix is the one the clients list; its metatraffic locator is
         where it listens. It lists the backup as a remote server, so the two exchange everything they learn.
         Run it on the host given in hosts.json: fastdds discovery -x tt_ds_primary@multihost.xml -->
    <participant profile_name="tt_ds_primary">
      <rtps>
        <name>tt-ds-primary</name>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_udp_rig_network</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.01.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.231.0.2</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.231.0.1</address><port>11811</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <!-- The backup discovery server: the same with the roles swapped (GUID prefix id 01). -->
    <participant profile_name="tt_ds_backup">
      <rtps>
        <name>tt-ds-backup</name>
        <prefix>44.53.01.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_udp_rig_network</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.231.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.231.0.2</address><port>11811</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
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
