# Comp2 with the heard critic: each agent's advantage reads its own row and its CommNet's
# communication vector (docs/model.md, "Critics").
defaults:
  - comp2
  - _self_

name: comp2_heard
label: "Comp2 (A: heard)"
color: "#117733"
critic:
  advantage: heard
