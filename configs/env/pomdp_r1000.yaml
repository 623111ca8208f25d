# The POMDP world with a visibility radius of 1000 m (default 2,100 m); a named scenario of the
# observability map (docs/model.md, "Scenarios"). Runs of different scenarios are never pooled.
defaults:
  - pomdp
  - _self_

name: pomdp_r1000
obs_radius_m: 1000.0
