# Proposed with one set of weights per kind of agent (actor.share_params: the followers share one DNN).
defaults:
  - proposed
  - _self_

name: proposed_shared
label: "Proposed-shared"
color: "#CC6677"
actor:
  share_params: true
