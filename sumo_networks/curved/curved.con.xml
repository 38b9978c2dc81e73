<?xml version="1.0" encoding="UTF-8"?>
<!-- Junction lane lengths are pinned to exact binary fractions (the junction grid of make.sh). -->
<connections>
    <connection from="hw_in" to="acc" fromLane="0" toLane="1" length="4.00"/>
    <connection from="ramp" to="acc" fromLane="0" toLane="0" length="4.00"/>
    <connection from="acc" to="hw_out" fromLane="1" toLane="0" length="8.00"/>
</connections>
