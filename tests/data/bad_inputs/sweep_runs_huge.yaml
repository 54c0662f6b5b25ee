# a million runs
name: bad_mc
base: ../../../scenarios/unicycle_turning.yaml
runs: 1000000
