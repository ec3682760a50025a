- id: jumpcheck
  name: jumpcheck
  description: Check the jump conditions of jump-state documents (JSON, NPZ, HDF5, netCDF).
  entry: jumpcheck validate
  language: python
  files: \.(h5|hdf5|json|nc|npz)$
  types: [file]
  pass_filenames: true
  args: [--quiet]
