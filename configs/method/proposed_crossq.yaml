# Proposed with CrossQ (Bhatt et al., ICLR 2024): no target critic, s and s' through the
# batch-renormalised twin critics in one forward (docs/model.md, "Critics"). A lever of learning
# per minute under test (docs/decisions.md, "Levers of learning per minute"), not a default.
defaults:
  - proposed
  - _self_

name: proposed_crossq
label: "Proposed (CrossQ)"
color: "#44AA99"
crossq: true
critic:
  batch_renorm: true
