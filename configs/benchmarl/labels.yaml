# What tables and figures call BenchMARL's algorithms (a run's method is benchmarl_<algorithm>) and the
# colour they are drawn in; an algorithm not listed is shown as "<ALGORITHM> (BenchMARL)" in the next colour.
mappo: {label: "MAPPO (BenchMARL)", color: "tab:purple"}
ippo: {label: "IPPO (BenchMARL)", color: "orchid"}
masac: {label: "MASAC (BenchMARL)", color: "tab:orange"}
qmix: {label: "QMIX (BenchMARL)", color: "tab:cyan"}
vdn: {label: "VDN (BenchMARL)", color: "tab:olive"}
iql: {label: "IQL (BenchMARL)", color: "tab:gray"}
