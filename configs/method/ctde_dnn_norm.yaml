# CTDE-DNN with the own-row critic on normalised residual trunks: the same lever for the methods
# that do not communicate (docs/model.md, "Critics").
defaults:
  - ctde_dnn
  - _self_

name: ctde_dnn_norm
label: "CTDE-DNN (norm + residual)"
color: "#DDCC77"
critic:
  layer_norm: true
  residual: true
