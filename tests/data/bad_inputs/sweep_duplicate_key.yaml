name: bad_mc
base: ../../../scenarios/unicycle_turning.yaml
runs: 4
runs: 8
