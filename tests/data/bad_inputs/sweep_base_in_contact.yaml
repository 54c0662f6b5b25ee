# the base scenario starts in contact
name: bad_mc
base: starts_in_contact.yaml
runs: 4
