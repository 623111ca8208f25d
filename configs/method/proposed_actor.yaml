# Proposed whose critic advantage reads what each agent's actor reads (critic.advantage: actor):
# every observation for the CommNet leader, the own one for the followers.
defaults:
  - proposed
  - _self_

name: proposed_actor
label: "Proposed (A: actor)"
color: "#88CCEE"
critic:
  advantage: actor
