<?xml version="1.0" encoding="UTF-8"?>
<!-- Taper-type on-ramp merge: one highway lane and one on-ramp lane that ends at the merge point.
     The goal line (merge point) is at world x = 0; see geometry.toml. -->
<nodes>
    <node id="hw_start"   x="-1000.0" y="0.0"   type="priority"/>
    <node id="ramp_start" x="-296.0"  y="-28.0" type="priority"/>
    <node id="merge_in"   x="-200.0"  y="0.0"   type="priority"/>
    <node id="merge_out"  x="50.0"    y="0.0"   type="priority"/>
    <node id="hw_end"     x="1550.0"  y="0.0"   type="priority"/>
</nodes>
