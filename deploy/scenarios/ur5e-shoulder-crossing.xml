<?xml version="1.0"?>
<scenario name="ur5e-shoulder-crossing">
  <description>
    The UR5e (deploy/robots/ur5e.urdf) through its shoulder singularity, the third factor of
    det J = s3 s5 a2 a3 (c2 a2 + c23 a3 + s234 d5): the flange, tool pointing down, moves 0.5 m
    along x at height 0.62 m in the plane y = -0.1333 m (-d4), orientation held, in 4 s. With the
    tool down the wrist point O5 (where axes 5 and 6 meet) is straight above the flange, so it
    crosses the plane through axes 1 and 2 (c2 a2 + c23 a3 + s234 d5 = 0) at x = 0, over the
    shoulder: the arm goes from reaching forward (q2 = -2.74 rad) to reaching back over itself
    (q2 = -2.05 rad) with joint 1 at rest. The singular direction there is the translation along
    axis 2 (y), orthogonal to the motion, as at the PUMA's shoulder (shoulder-crossing). Wrist and
    elbow stay far from singular (q5 = -pi/2, q3 from 1.27 to 1.58 rad). The generic SVD model
    decides the region and its type.
  </description>
  <robot urdf="../robots/ur5e.urdf"/>
  <plant dt="0.001" friction="on" limits="on"/>
  <sensors encoder_counts="4000" velocity="estimated"/>
  <initial q="0 -2.737615471 1.271778691 -0.104959547 -1.570796327 0"/>
  <start position="0.25 -0.1333 0.62" tolerance="1e-6"/>
  <controlled_point frame="flange"/>
  <regions model="svd"/>
  <move duration="4.0" position="-0.25 -0.1333 0.62" orientation="hold"/>
  <settle duration="1.5"/>
</scenario>
