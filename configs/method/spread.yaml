# Reference: a hand-written formation. Agent m flies to the spot at angle
# first_angle_deg + 360 m / M on a circle of radius_m around the map centre, moves to
# altitude level `level` (an index into env.altitude_levels_m), then hovers. No learning.
defaults:
  - /schema/method/spread@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: spread
label: "Spread (reference)"
color: "#999933"
algorithm: spread
radius_m: 1500.0
first_angle_deg: 30.0
level: 1
