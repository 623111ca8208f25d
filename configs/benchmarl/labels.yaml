# What tables and figures call BenchMARL's algorithms (a run's method is benchmarl_<algorithm>, or
# benchmarl_<algorithm>_<model> for a policy model other than mlp) and the colour they are drawn in; an
# algorithm not listed is shown as "<ALGORITHM> (BenchMARL)" in the next colour. Runs copy theirs into config.yaml.
mappo: {label: "MAPPO (BenchMARL)", color: "tab:purple"}
ippo: {label: "IPPO (BenchMARL)", color: "orchid"}
masac: {label: "MASAC (BenchMARL)", color: "tab:orange"}
qmix: {label: "QMIX (BenchMARL)", color: "tab:cyan"}
vdn: {label: "VDN (BenchMARL)", color: "tab:olive"}
iql: {label: "IQL (BenchMARL)", color: "tab:gray"}
mappo_commnet: {label: "MAPPO + CommNet (BenchMARL)", color: "indigo"}
