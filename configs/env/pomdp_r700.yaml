# The POMDP world with a visibility radius of 700 m (default 2,100 m); a named scenario of the
# observability map (docs/model.md, "Scenarios"). Runs of different scenarios are never pooled.
defaults:
  - pomdp
  - _self_

name: pomdp_r700
obs_radius_m: 700.0
