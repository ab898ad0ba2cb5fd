<?xml version="1.0"?>
<scenario name="boundary-graze">
  <description>
    The wrist-crossing path with the tool axis tilted out of the arm's plane by asin(0.098), so that
    |sin q5| comes down to 0.098 near z = 0.37 m and rises again: the path runs along the boundary
    of the wrist region (s0 = 0.1), just inside it, while joint 4 turns by 1.6 rad (the near-singular
    wrist flip). A law that switches at the boundary rattles here.
  </description>
  <plant dt="0.001" friction="off" limits="on" encoder_counts="4000"/>
  <initial q="0.432345095 0.682765922 -2.850300351 0.153157178 0.689332031 -0.118475989"/>
  <start position="0.681 0.149 0.013" tolerance="1e-6"/>
  <controlled_point frame="flange"/>
  <move duration="5.0" position="0.681 0.150 0.50" orientation="hold"/>
  <settle duration="1.5"/>
</scenario>
