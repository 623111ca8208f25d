# Proposed whose critic credits hearing through a small input: each advantage reads the own row and
# what the agent's actor heard, detached (the leader its CommNet's communication vector; the DNN
# followers hear nothing, so theirs is the own-row advantage). docs/model.md, "Critics".
defaults:
  - proposed
  - _self_

name: proposed_heard
label: "Proposed (A: heard)"
color: "#CC6677"
critic:
  advantage: heard
