# The best fixed formation found (docs/decisions.md, "The reference levels"): a ±900 m square at
# 1500 m, the formation baseline of the headline tables (method=spread is the paper-style ring).
defaults:
  - spread
  - _self_

name: formation
label: "best fixed formation (reference)"
color: "#000000"
radius_m: 900.0
first_angle_deg: 45.0
level: 0
