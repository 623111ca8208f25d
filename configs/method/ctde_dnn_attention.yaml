# CTDE-DNN with the MAAC-style attention critic: one shared encoder, each agent's value and advantage
# read its encoding and an attention-weighted sum of the others' (docs/model.md, "Critics").
defaults:
  - ctde_dnn
  - _self_

name: ctde_dnn_attention
label: "CTDE-DNN (attention critic)"
color: "#44AA99"
critic:
  trunk: attention
