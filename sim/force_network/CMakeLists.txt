# sim/force_network/: hard-particle force networks of packings (the equilibrium operator's null
# space by SuiteSparseQR) and the Appendix C quantities. Filled in by issue 15.
