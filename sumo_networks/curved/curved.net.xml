<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 22:56:02 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="curved.nod.xml"/>
        <edge-files value="curved.edg.xml"/>
        <connection-files value="curved.con.xml"/>
    </input>

    <output>
        <output-file value="curved.net.xml"/>
        <output.street-names value="false"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-870.00,-172.24,1550.00,0.00" origBoundary="-870.00,-172.24,1550.00,0.00" projParameter="!"/>

    <edge id=":merge_in_0" function="internal">
        <lane id=":merge_in_0_0" index="0" speed="8.59" length="4.00" width="3.50" shape="-76.86,-6.31 -75.88,-5.71 -75.14,-5.39 -74.35,-5.27 -73.20,-5.25"/>
    </edge>
    <edge id=":merge_in_1" function="internal">
        <lane id=":merge_in_1_0" index="0" speed="40.00" length="4.00" width="3.50" shape="-77.23,-1.75 -73.20,-1.75"/>
    </edge>
    <edge id=":merge_out_0" function="internal">
        <lane id=":merge_out_0_0" index="0" speed="40.00" length="8.00" width="3.50" shape="46.00,-1.75 54.00,-1.75"/>
    </edge>

    <edge id="acc" from="merge_in" to="merge_out" priority="3" length="120.00">
        <lane id="acc_0" index="0" speed="40.00" length="120.00" width="3.50" acceleration="1" shape="-73.20,-5.25 46.00,-5.25"/>
        <lane id="acc_1" index="1" speed="40.00" length="120.00" width="3.50" shape="-73.20,-1.75 46.00,-1.75"/>
    </edge>
    <edge id="hw_in" from="hw_start" to="merge_in" priority="3" length="800.00">
        <lane id="hw_in_0" index="0" speed="40.00" length="800.00" width="3.50" shape="-870.00,-1.75 -77.23,-1.75"/>
    </edge>
    <edge id="hw_out" from="merge_out" to="hw_end" priority="3" length="1500.00">
        <lane id="hw_out_0" index="0" speed="40.00" length="1500.00" width="3.50" shape="54.00,-1.75 1550.00,-1.75"/>
    </edge>
    <edge id="ramp" from="ramp_start" to="merge_in" priority="1" length="200.00" shape="-138.90,-172.24 -140.23,-167.42 -141.40,-162.56 -142.41,-157.66 -143.25,-152.74 -143.93,-147.78 -144.44,-142.81 -144.79,-137.82 -144.97,-132.82 -144.99,-127.82 -144.83,-122.83 -144.51,-117.84 -144.03,-112.86 -143.38,-107.90 -142.56,-102.97 -141.58,-98.07 -140.44,-93.20 -139.14,-88.37 -137.67,-83.59 -136.05,-78.86 -134.27,-74.19 -132.34,-69.58 -130.25,-65.04 -128.01,-60.57 -125.63,-56.17 -123.10,-51.86 -120.43,-47.63 -117.61,-43.50 -114.67,-39.46 -111.59,-35.52 -108.38,-31.69 -105.04,-27.97 -101.58,-24.36 -98.00,-20.86 -94.31,-17.49 -90.51,-14.24 -86.60,-11.12 -82.59,-8.14 -78.49,-5.28 -74.29,-2.57 -70.00,0.00">
        <lane id="ramp_0" index="0" speed="22.22" length="200.00" width="3.50" shape="-137.21,-171.77 -138.54,-166.98 -139.69,-162.18 -140.69,-157.34 -141.52,-152.47 -142.19,-147.57 -142.70,-142.66 -143.04,-137.73 -143.22,-132.79 -143.24,-127.84 -143.08,-122.91 -142.77,-117.98 -142.29,-113.06 -141.65,-108.16 -140.84,-103.29 -139.87,-98.44 -138.74,-93.63 -137.46,-88.85 -136.01,-84.13 -134.40,-79.46 -132.64,-74.84 -130.74,-70.28 -128.67,-65.80 -126.46,-61.38 -124.11,-57.03 -121.61,-52.77 -118.97,-48.59 -116.18,-44.51 -113.27,-40.51 -110.23,-36.62 -107.06,-32.84 -103.76,-29.16 -100.34,-25.59 -96.80,-22.13 -93.15,-18.80 -89.40,-15.59 -85.53,-12.51 -81.57,-9.56 -77.51,-6.73 -76.86,-6.31"/>
    </edge>

    <junction id="hw_end" type="dead_end" x="1550.00" y="0.00" incLanes="hw_out_0" intLanes="" shape="1550.00,-3.50 1550.00,0.00"/>
    <junction id="hw_start" type="dead_end" x="-870.00" y="0.00" incLanes="" intLanes="" shape="-870.00,0.00 -870.00,-3.50"/>
    <junction id="merge_in" type="priority" x="-70.00" y="0.00" incLanes="ramp_0 hw_in_0" intLanes=":merge_in_0_0 :merge_in_1_0" shape="-73.20,0.00 -73.20,-7.00 -74.29,-7.04 -74.67,-7.11 -75.03,-7.26 -75.44,-7.48 -75.96,-7.81 -77.76,-4.81 -76.80,-4.08 -76.61,-3.83 -76.62,-3.65 -76.83,-3.54 -77.23,-3.50 -77.23,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="merge_out" type="priority" x="50.00" y="0.00" incLanes="acc_0 acc_1" intLanes=":merge_out_0_0" shape="54.00,0.00 54.00,-3.50 50.96,-4.41 49.04,-6.09 47.81,-6.74 46.00,-7.00 46.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="ramp_start" type="dead_end" x="-138.90" y="-172.24" incLanes="" intLanes="" shape="-138.90,-172.24 -135.53,-171.31"/>

    <connection from="acc" to="hw_out" fromLane="1" toLane="0" length="8.00" via=":merge_out_0_0" dir="s" state="M"/>
    <connection from="hw_in" to="acc" fromLane="0" toLane="1" length="4.00" via=":merge_in_1_0" dir="s" state="M"/>
    <connection from="ramp" to="acc" fromLane="0" toLane="0" length="4.00" via=":merge_in_0_0" dir="s" state="M"/>

    <connection from=":merge_in_0" to="acc" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_in_1" to="acc" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":merge_out_0" to="hw_out" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
