# fassmc_tuning (closed-loop cost, exact gradients, NLopt search, gain sets)
# is built here once it has sources; it will link fassmc_core and nothing above it.
