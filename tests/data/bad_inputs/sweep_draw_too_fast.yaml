# some draws exceed the cap on speeds
name: bad_mc
base: ../../../scenarios/unicycle_turning.yaml
runs: 200
seed: 0
vary:
  initial.v:
    normal:
    - 45.0
    - 5.0
