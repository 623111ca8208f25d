# What tables and figures call BenchMARL's algorithms (a run's method is benchmarl_<algorithm>, or
# benchmarl_<algorithm>_<model> for a policy model other than mlp) and the colour they are drawn in; an
# algorithm not listed is shown as "<ALGORITHM> (BenchMARL)" in the next colour. Runs copy theirs into config.yaml.
mappo: {label: "MAPPO (BenchMARL)", color: "#332288"}
ippo: {label: "IPPO (BenchMARL)", color: "#88CCEE"}
masac: {label: "MASAC (BenchMARL)", color: "#882255"}
qmix: {label: "QMIX (BenchMARL)", color: "#DDCC77"}
vdn: {label: "VDN (BenchMARL)", color: "#117733"}
iql: {label: "IQL (BenchMARL)", color: "#999999"}
mappo_commnet: {label: "MAPPO + CommNet (BenchMARL)", color: "#AA4499"}
