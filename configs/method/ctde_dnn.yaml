# Proposed without communication: the same CTDE trainer and centralised critic, every agent
# (the leader too) a DNN on its own observation. The ablation of "Does communication matter?".
defaults:
  - proposed
  - _self_

name: ctde_dnn
label: "CTDE-DNN"
color: "#E69F00"
actor:
  actor: dnn
