# Broadcast with the heard critic: each follower's advantage reads its own row and the leader's
# message, the leader's its row and its communication vector (docs/model.md, "Critics").
defaults:
  - broadcast
  - _self_

name: broadcast_heard
label: "Broadcast (A: heard)"
color: "#AA4499"
critic:
  advantage: heard
