# Fully observable variant: the POMDP world with every entity visible.
defaults:
  - pomdp
  - _self_

name: fomdp
observability: full
