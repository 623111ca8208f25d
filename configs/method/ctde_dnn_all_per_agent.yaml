# CTDE-DNN whose advantage reads every row through one MLP per agent: the own-row critic's capacity
# with the crediting critic's input (docs/model.md, "Critics").
defaults:
  - ctde_dnn
  - _self_

name: ctde_dnn_all_per_agent
label: "CTDE-DNN (A: all, per agent)"
color: "#882255"
critic:
  advantage: all_per_agent
