# CommNet as a BenchMARL model (uavmarl/integrations/benchmarl_commnet.py): scripts/run_benchmarl.py --model commnet.
# The sizes of the paper's CommNet (docs/model.md, "Networks"): an encoder, 4 communication layers of 64, ReLU;
# a decoder shared by the rows gives each agent's output from its own final state.
name: commnet

num_cells: 64
comm_layers: 4
activation_class: torch.nn.ReLU
activation_kwargs: null
