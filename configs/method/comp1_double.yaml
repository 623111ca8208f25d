# Comp1 as plain double DQN: the next action by the online network, its value by the target network.
defaults:
  - comp1
  - _self_

name: comp1_double
label: "Comp1-double"
color: "#88CCEE"
double_dqn: true
dueling: false
