# Proposed with every critic advantage on the agent's own observation (critic.advantage: own), named
# for the runs that set it apart from a Proposed whose default was then the per-actor critic.
defaults:
  - proposed
  - _self_

name: proposed_own
label: "Proposed-own"
color: "#882255"
critic:
  advantage: own
