<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 21:42:58 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="taper.nod.xml"/>
        <edge-files value="taper.edg.xml"/>
        <connection-files value="taper.con.xml"/>
    </input>

    <output>
        <output-file value="taper.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="-1000.00,-28.00,1550.00,0.00" origBoundary="-1000.00,-28.00,1550.00,0.00" projParameter="!"/>

    <edge id=":merge_in_0" function="internal">
        <lane id=":merge_in_0_0" index="0" speed="29.42" length="3.44" shape="-212.40,-5.28 -211.42,-5.01 -210.73,-4.86 -210.03,-4.81 -209.01,-4.80"/>
    </edge>
    <edge id=":merge_in_1" function="internal">
        <lane id=":merge_in_1_0" index="0" speed="40.00" length="3.46" shape="-212.47,-1.60 -209.01,-1.60"/>
    </edge>
    <edge id=":merge_out_0" function="internal">
        <lane id=":merge_out_0_0" index="0" speed="40.00" length="8.00" shape="46.00,-1.60 54.00,-1.60"/>
    </edge>

    <edge id="acc" from="merge_in" to="merge_out" priority="3" length="250.00">
        <lane id="acc_0" index="0" speed="40.00" length="250.00" acceleration="1" shape="-209.01,-4.80 46.00,-4.80"/>
        <lane id="acc_1" index="1" speed="40.00" length="250.00" shape="-209.01,-1.60 46.00,-1.60"/>
    </edge>
    <edge id="hw_in" from="hw_start" to="merge_in" priority="3" length="800.00">
        <lane id="hw_in_0" index="0" speed="40.00" length="800.00" shape="-1000.00,-1.60 -212.47,-1.60"/>
    </edge>
    <edge id="hw_out" from="merge_out" to="hw_end" priority="3" length="1500.00">
        <lane id="hw_out_0" index="0" speed="40.00" length="1500.00" shape="54.00,-1.60 1550.00,-1.60"/>
    </edge>
    <edge id="ramp" from="ramp_start" to="merge_in" priority="1" length="100.00">
        <lane id="ramp_0" index="0" speed="40.00" length="100.00" shape="-295.55,-29.54 -212.40,-5.28"/>
    </edge>

    <junction id="hw_end" type="dead_end" x="1550.00" y="0.00" incLanes="hw_out_0" intLanes="" shape="1550.00,-3.20 1550.00,0.00"/>
    <junction id="hw_start" type="dead_end" x="-1000.00" y="0.00" incLanes="" intLanes="" shape="-1000.00,0.00 -1000.00,-3.20"/>
    <junction id="merge_in" type="priority" x="-200.00" y="0.00" incLanes="ramp_0 hw_in_0" intLanes=":merge_in_0_0 :merge_in_1_0" shape="-209.01,0.00 -209.01,-6.40 -210.12,-6.42 -210.51,-6.45 -210.89,-6.53 -211.34,-6.64 -211.95,-6.82 -212.85,-3.75 -212.47,-3.20 -212.47,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="merge_out" type="priority" x="50.00" y="0.00" incLanes="acc_0 acc_1" intLanes=":merge_out_0_0" shape="54.00,0.00 54.00,-3.20 50.97,-4.03 49.03,-5.57 47.79,-6.16 46.00,-6.40 46.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="ramp_start" type="dead_end" x="-296.00" y="-28.00" incLanes="" intLanes="" shape="-296.00,-28.00 -295.10,-31.07"/>

    <connection from="acc" to="hw_out" fromLane="1" toLane="0" via=":merge_out_0_0" dir="s" state="M"/>
    <connection from="hw_in" to="acc" fromLane="0" toLane="1" via=":merge_in_1_0" dir="s" state="M"/>
    <connection from="ramp" to="acc" fromLane="0" toLane="0" via=":merge_in_0_0" dir="s" state="M"/>

    <connection from=":merge_in_0" to="acc" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_in_1" to="acc" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":merge_out_0" to="hw_out" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
