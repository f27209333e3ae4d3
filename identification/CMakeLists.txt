# fassmc_identification (Ceres parameter identification, identifiability, excitation)
# is built here once it has sources; it will link fassmc_core and nothing above it.
