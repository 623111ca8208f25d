# Reference: centralised one-step lookahead that knows the model (uavmarl/methods/reference.py).
# Coordinate ascent over the agents' actions on the next step's team reward, until no agent
# changes or max_sweeps sweeps. No learning; the level to compare learners against.
defaults:
  - /schema/method/planner@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: planner
label: "full-state one-step oracle (reference)"
color: "#56B4E9"
algorithm: planner
max_sweeps: 4
