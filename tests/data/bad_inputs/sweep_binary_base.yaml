# the base scenario is a binary file
name: bad_mc
base: binary.yaml
runs: 4
