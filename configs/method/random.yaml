# Random: uniform random actions; no learning; logged like the other methods.
defaults:
  - /schema/method/random@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: random
label: "Random"
color: "#999999"
algorithm: random
