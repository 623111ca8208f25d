# Comp2 with every critic advantage on the agent's own observation (critic.advantage: own).
defaults:
  - comp2
  - _self_

name: comp2_own
label: "Comp2-own"
color: "#117733"
critic:
  advantage: own
