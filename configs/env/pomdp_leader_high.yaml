# The POMDP world with the paper's higher post for agent M-1, "at a higher altitude than other
# non-leader agents" (Section III), for every method: its levels 2,500-3,000 m lie above the
# followers' 1,500-2,500 m (the ceiling raised to 3,000 m). docs/model.md, "Scenarios".
defaults:
  - pomdp
  - _self_

name: pomdp_leader_high
max_altitude_m: 3000.0
leader_altitude_levels_m: [2500.0, 2750.0, 3000.0]
