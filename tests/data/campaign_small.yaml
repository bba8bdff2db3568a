# A small campaign for the tests (tests/campaign.sh): 2 observers x 2 seeds
# on the small tuning set, with few evaluations.  The model is the one the
# test identifies first (--model).
format: hosmo-campaign/1
name: small
models: [model.yaml]
observers: [super_twisting, momentum]
decisions: [threshold]
tuning_sets: [tuning_small.yaml]
seeds: [1, 2]
tune: {max_evals: 30}
