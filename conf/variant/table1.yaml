# @package _global_
# Algorithm 1 with Table 1's hyperparameters: the package's defaults, unchanged.
tag: table1
