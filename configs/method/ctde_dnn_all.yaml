# CTDE-DNN (no communication: every actor a DNN on its own observation) with the critic of
# proposed_all (critic.advantage: all): the control of the communication ablation.
defaults:
  - ctde_dnn
  - _self_

name: ctde_dnn_all
label: "CTDE-DNN (A: all)"
color: "#882255"
critic:
  advantage: all
