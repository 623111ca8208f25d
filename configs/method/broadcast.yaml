# Broadcast: Proposed whose leader also speaks. The CommNet leader (agent M-1) reads every
# observation and outputs its logits and a message of message_dim values (tanh); every follower's
# DNN reads its own observation and that message, one broadcast vector per step, trained end to
# end. Critic of proposed_all (critic.advantage: all). docs/model.md, "Methods".
defaults:
  - proposed
  - _self_

name: broadcast
label: "Broadcast (A: all)"
color: "#CC79A7"
actor:
  actor: leader_broadcast
  message_dim: 16
critic:
  advantage: all
