# CTDE-DNN with the crediting critic (advantage: all) on normalised residual trunks, value and
# advantage (docs/model.md, "Critics").
defaults:
  - ctde_dnn_all
  - _self_

name: ctde_dnn_all_norm
label: "CTDE-DNN (A: all, norm + residual)"
color: "#117733"
critic:
  layer_norm: true
  residual: true
