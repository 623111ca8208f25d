# Comp2 (every agent a CommNet over all observations) with the critic of proposed_all
# (critic.advantage: all; for Comp2 that is also what each actor reads).
defaults:
  - comp2
  - _self_

name: comp2_all
label: "Comp2 (A: all)"
color: "#117733"
critic:
  advantage: all
