- id: jumpcheck
  name: jumpcheck
  description: Check the jump conditions of jump-state documents (JSON or NPZ).
  entry: jumpcheck validate
  language: python
  files: \.(json|npz)$
  types: [file]
  pass_filenames: true
  args: [--quiet]
