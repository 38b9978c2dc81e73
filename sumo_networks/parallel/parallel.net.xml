<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13 22:56:00 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="parallel.nod.xml"/>
        <edge-files value="parallel.edg.xml"/>
        <connection-files value="parallel.con.xml"/>
    </input>

    <output>
        <output-file value="parallel.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="-1075.00,-16.80,1550.00,0.00" origBoundary="-1075.00,-16.80,1550.00,0.00" projParameter="!"/>

    <edge id=":merge_in_0" function="internal">
        <lane id=":merge_in_0_0" index="0" speed="29.42" length="3.50" shape="-287.40,-5.28 -286.42,-5.01 -285.73,-4.86 -285.03,-4.81 -284.01,-4.80"/>
    </edge>
    <edge id=":merge_in_1" function="internal">
        <lane id=":merge_in_1_0" index="0" speed="33.33" length="3.50" shape="-287.47,-1.60 -284.01,-1.60"/>
    </edge>
    <edge id=":merge_out_0" function="internal">
        <lane id=":merge_out_0_0" index="0" speed="33.33" length="8.00" shape="46.02,-1.60 54.00,-1.60"/>
    </edge>
    <edge id=":taper_in_0" function="internal">
        <lane id=":taper_in_0_0" index="0" speed="33.33" length="10.00" shape="-30.00,-4.80 -20.00,-4.80"/>
        <lane id=":taper_in_0_1" index="1" speed="33.33" length="10.00" shape="-30.00,-1.60 -20.00,-1.60"/>
    </edge>

    <edge id="acc" from="taper_in" to="merge_out" priority="3" length="75.00">
        <lane id="acc_0" index="0" speed="33.33" length="75.00" customShape="1" shape="-20.00,-4.80 0.00,-4.80 46.04,-3.33"/>
        <lane id="acc_1" index="1" speed="33.33" length="75.00" shape="-20.00,-1.60 46.02,-1.60"/>
    </edge>
    <edge id="hw_in" from="hw_start" to="merge_in" priority="3" length="800.00">
        <lane id="hw_in_0" index="0" speed="33.33" length="800.00" shape="-1075.00,-1.60 -287.47,-1.60"/>
    </edge>
    <edge id="hw_out" from="merge_out" to="hw_end" priority="3" length="1500.00">
        <lane id="hw_out_0" index="0" speed="33.33" length="1500.00" shape="54.00,-1.60 1550.00,-1.60"/>
    </edge>
    <edge id="par" from="merge_in" to="taper_in" priority="3" length="250.00">
        <lane id="par_0" index="0" speed="33.33" length="250.00" acceleration="1" shape="-284.01,-4.80 -30.00,-4.80"/>
        <lane id="par_1" index="1" speed="33.33" length="250.00" shape="-284.01,-1.60 -30.00,-1.60"/>
    </edge>
    <edge id="ramp" from="ramp_start" to="merge_in" priority="1" length="60.00">
        <lane id="ramp_0" index="0" speed="33.33" length="60.00" shape="-332.15,-18.34 -287.40,-5.28"/>
    </edge>

    <junction id="hw_end" type="dead_end" x="1550.00" y="0.00" incLanes="hw_out_0" intLanes="" shape="1550.00,-3.20 1550.00,0.00"/>
    <junction id="hw_start" type="dead_end" x="-1075.00" y="0.00" incLanes="" intLanes="" shape="-1075.00,0.00 -1075.00,-3.20"/>
    <junction id="merge_in" type="priority" x="-275.00" y="0.00" incLanes="ramp_0 hw_in_0" intLanes=":merge_in_0_0 :merge_in_1_0" shape="-284.01,0.00 -284.01,-6.40 -285.12,-6.42 -285.51,-6.45 -285.89,-6.53 -286.34,-6.64 -286.95,-6.82 -287.85,-3.75 -287.47,-3.20 -287.47,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="merge_out" type="priority" x="50.00" y="0.00" incLanes="acc_0 acc_1" intLanes=":merge_out_0_0" shape="54.00,0.00 54.00,-3.20 51.04,-3.62 50.03,-4.01 49.02,-4.42 47.77,-4.75 46.05,-4.93 46.00,0.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="ramp_start" type="dead_end" x="-332.60" y="-16.80" incLanes="" intLanes="" shape="-332.60,-16.80 -331.70,-19.87"/>
    <junction id="taper_in" type="priority" x="-25.00" y="0.00" incLanes="par_0 par_1" intLanes=":taper_in_0_0 :taper_in_0_1" shape="-30.00,0.00 -20.00,0.00 -20.00,-6.40 -30.00,-6.40" customShape="1">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>

    <connection from="acc" to="hw_out" fromLane="1" toLane="0" length="8.00" via=":merge_out_0_0" dir="s" state="M"/>
    <connection from="hw_in" to="par" fromLane="0" toLane="1" length="3.50" via=":merge_in_1_0" dir="s" state="M"/>
    <connection from="par" to="acc" fromLane="0" toLane="0" length="10.00" via=":taper_in_0_0" dir="s" state="M"/>
    <connection from="par" to="acc" fromLane="1" toLane="1" length="10.00" via=":taper_in_0_1" dir="s" state="M"/>
    <connection from="ramp" to="par" fromLane="0" toLane="0" length="3.50" via=":merge_in_0_0" dir="s" state="M"/>

    <connection from=":merge_in_0" to="par" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_in_1" to="par" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":merge_out_0" to="hw_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":taper_in_0" to="acc" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":taper_in_0" to="acc" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
