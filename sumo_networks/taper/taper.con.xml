<?xml version="1.0" encoding="UTF-8"?>
<connections>
    <connection from="hw_in"  to="acc"    fromLane="0" toLane="1"/>
    <connection from="ramp"   to="acc"    fromLane="0" toLane="0"/>
    <connection from="acc"    to="hw_out" fromLane="1" toLane="0"/>
</connections>
