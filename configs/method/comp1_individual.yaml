# Comp1 (plain DQN, as when it ran) with each agent learning its own reward r_m instead of the team's.
defaults:
  - comp1
  - _self_

name: comp1_individual
label: "Comp1-individual"
color: "#332288"
reward: individual
dueling: false
