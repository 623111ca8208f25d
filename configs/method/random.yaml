# Random: uniform random actions; no learning; logged like the other methods.
name: random
algorithm: random
