# Comp2: every agent its own CommNet over all observations; same trainer as Proposed.
defaults:
  - proposed
  - _self_

name: comp2
label: "Comp2"
color: "#009E73"
actor:
  actor: commnet
