# Proposed with a critic that can credit hearing: the dueling critic's advantage A_m reads every
# agent's observation, for every agent (critic.advantage: all). With ctde_dnn_all it is the clean
# ablation of communication: the same critic, only the leader's actor differs (docs/model.md, "Methods").
defaults:
  - proposed
  - _self_

name: proposed_all
label: "Proposed (A: all)"
color: "#CC6677"
critic:
  advantage: all
