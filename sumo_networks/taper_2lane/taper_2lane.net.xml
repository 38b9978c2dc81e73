<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 22:55:59 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="taper_2lane.nod.xml"/>
        <edge-files value="taper_2lane.edg.xml"/>
        <connection-files value="taper_2lane.con.xml"/>
    </input>

    <output>
        <output-file value="taper_2lane.net.xml"/>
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
        <lane id=":merge_in_0_0" index="0" speed="29.42" length="3.50" shape="-223.37,-8.48 -222.39,-8.21 -221.71,-8.06 -221.01,-8.01 -219.99,-8.00"/>
    </edge>
    <edge id=":merge_in_1" function="internal">
        <lane id=":merge_in_1_0" index="0" speed="40.00" length="3.50" shape="-223.44,-4.80 -219.99,-4.80"/>
        <lane id=":merge_in_1_1" index="1" speed="40.00" length="3.50" shape="-223.44,-1.60 -219.99,-1.60"/>
    </edge>
    <edge id=":merge_out_0" function="internal">
        <lane id=":merge_out_0_0" index="0" speed="40.00" length="8.00" shape="46.00,-4.80 54.00,-4.80"/>
        <lane id=":merge_out_0_1" index="1" speed="40.00" length="8.00" shape="46.00,-1.60 54.00,-1.60"/>
    </edge>

    <edge id="acc" from="merge_in" to="merge_out" priority="3" length="250.00">
        <lane id="acc_0" index="0" speed="40.00" length="250.00" acceleration="1" shape="-219.99,-8.00 46.00,-8.00"/>
        <lane id="acc_1" index="1" speed="40.00" length="250.00" shape="-219.99,-4.80 46.00,-4.80"/>
        <lane id="acc_2" index="2" speed="40.00" length="250.00" shape="-219.99,-1.60 46.00,-1.60" changeRight="emergency"/>
    </edge>
    <edge id="hw_in" from="hw_start" to="merge_in" priority="3" length="800.00">
        <lane id="hw_in_0" index="0" speed="40.00" length="800.00" shape="-1000.00,-4.80 -223.44,-4.80"/>
        <lane id="hw_in_1" index="1" speed="40.00" length="800.00" shape="-1000.00,-1.60 -223.44,-1.60" changeRight="emergency"/>
    </edge>
    <edge id="hw_out" from="merge_out" to="hw_end" priority="3" length="1500.00">
        <lane id="hw_out_0" index="0" speed="40.00" length="1500.00" shape="54.00,-4.80 1550.00,-4.80"/>
        <lane id="hw_out_1" index="1" speed="40.00" length="1500.00" shape="54.00,-1.60 1550.00,-1.60" changeRight="emergency"/>
    </edge>
    <edge id="ramp" from="ramp_start" to="merge_in" priority="1" length="100.00">
        <lane id="ramp_0" index="0" speed="40.00" length="100.00" shape="-295.55,-29.54 -223.37,-8.48"/>
    </edge>

    <junction id="hw_end" type="dead_end" x="1550.00" y="0.00" incLanes="hw_out_0 hw_out_1" intLanes="" shape="1550.00,-6.40 1550.00,0.00"/>
    <junction id="hw_start" type="dead_end" x="-1000.00" y="0.00" incLanes="" intLanes="" shape="-1000.00,0.00 -1000.00,-6.40"/>
    <junction id="merge_in" type="priority" x="-200.00" y="0.00" incLanes="ramp_0 hw_in_0 hw_in_1" intLanes=":merge_in_0_0 :merge_in_1_0 :merge_in_1_1" shape="-219.99,0.00 -219.99,-9.60 -221.09,-9.62 -221.48,-9.65 -221.86,-9.73 -222.32,-9.84 -222.93,-10.02 -223.82,-6.95 -223.44,-6.40 -223.44,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="merge_out" type="priority" x="50.00" y="0.00" incLanes="acc_0 acc_1 acc_2" intLanes=":merge_out_0_0 :merge_out_0_1" shape="54.00,0.00 54.00,-6.40 50.97,-7.23 49.03,-8.77 47.79,-9.36 46.00,-9.60 46.00,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="ramp_start" type="dead_end" x="-296.00" y="-28.00" incLanes="" intLanes="" shape="-296.00,-28.00 -295.10,-31.07"/>

    <connection from="acc" to="hw_out" fromLane="1" toLane="0" length="8.00" via=":merge_out_0_0" dir="s" state="M"/>
    <connection from="acc" to="hw_out" fromLane="2" toLane="1" length="8.00" via=":merge_out_0_1" dir="s" state="M"/>
    <connection from="hw_in" to="acc" fromLane="0" toLane="1" length="3.50" via=":merge_in_1_0" dir="s" state="M"/>
    <connection from="hw_in" to="acc" fromLane="1" toLane="2" length="3.50" via=":merge_in_1_1" dir="s" state="M"/>
    <connection from="ramp" to="acc" fromLane="0" toLane="0" length="3.50" via=":merge_in_0_0" dir="s" state="M"/>

    <connection from=":merge_in_0" to="acc" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_in_1" to="acc" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":merge_in_1" to="acc" fromLane="1" toLane="2" dir="s" state="M"/>
    <connection from=":merge_out_0" to="hw_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_out_0" to="hw_out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
