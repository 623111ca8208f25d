# Comp1 with its dueling Q-network, named apart from runs of plain DQN (comp1's default today).
defaults:
  - comp1
  - _self_

name: comp1_dueling
label: "Comp1-dueling"
color: "#332288"
dueling: true
