# An example tuning campaign for the COMAU SMART3-S2 arm (docs/campaigns.md):
# two observer kinds x two decision kinds x two seeds of the global phase =
# 8 tunings on the bundled tuning set, each with fewer evaluations than a
# default `hosmo tune`.  The main job (scripts/run.sh) runs it with --model
# set to the model it identified:
#   hosmo campaign configs/campaigns/comau_example.yaml --out out/campaign \
#     --model out/identification/comau_model.yaml
#   mpirun -np 2 hosmo campaign configs/campaigns/comau_example.yaml ...
format: hosmo-campaign/1
name: comau_example
# Paths are relative to this file.
models: [../../out/identification/comau_model.yaml]
observers: [super_twisting, sub_optimal]
decisions: [threshold, cusum]
tuning_sets: [../tuning/comau_default.yaml]
seeds: [1, 2]
tune:
  max_evals: 150
  margin: 1.2
