<?xml version="1.0" encoding="UTF-8"?>
<!-- Lengths are pinned so that lane positions are exact metres.
     acc: lane 0 is the acceleration (ramp) lane, lane 1 the traffic lane. Lane 0 has no outgoing
     connection; the goal line sits 200 m along it, 50 m before its end, so a vehicle that crosses
     the goal in a step (at most 4 m at 40 m/s) changes lane long before SUMO would stop it. -->
<edges>
    <edge id="hw_in"  from="hw_start"   to="merge_in"  numLanes="1" speed="40.0" length="800.0"  priority="3"/>
    <edge id="ramp"   from="ramp_start" to="merge_in"  numLanes="1" speed="40.0" length="100.0"  priority="1"/>
    <edge id="acc"    from="merge_in"   to="merge_out" numLanes="2" speed="40.0" length="250.0"  priority="3"/>
    <edge id="hw_out" from="merge_out"  to="hw_end"    numLanes="1" speed="40.0" length="1500.0" priority="3"/>
</edges>
