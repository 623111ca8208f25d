# BenchMARL task "uavbs/pomdp": the multi-UAV access world (uavmarl.envs.UAVBSEnv) as it is,
# loaded by uavmarl.integrations.benchmarl.UAVBSTask.POMDP.get_from_yaml().
env: pomdp              # the world: configs/env/<env>.yaml
env_overrides: {}       # any key of configs/env/pomdp.yaml, e.g. {n_ues: 50, rate_model: mcs}
# info entries kept in BenchMARL's batches (the rest are dropped by an ExcludeTransform);
# these are the ones the project's episode metrics read (support rate, QoS, overlap, served
# UEs, energy, failures). The dropped ones (ue_pos, uav_pos, rate_mbps, ue_service, step) are
# most of a step's info.
keep_info: [support_rate, overlap, qos, serving_uav, energy, uav_active]
