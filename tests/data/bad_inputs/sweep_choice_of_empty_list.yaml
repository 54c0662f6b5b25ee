# {choice: [[]]} draws [] for a number
name: bad_mc
base: ../../../scenarios/unicycle_turning.yaml
runs: 4
vary:
  initial.y:
    choice:
    - []
