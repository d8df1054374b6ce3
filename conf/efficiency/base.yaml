# @package _global_
# Sample efficiency, the baseline: the reliable job as it is (conf/pair/), only
# evaluated every 50 iterations by +experiment=sample_efficient. Its own row of a study.
tag: se_base
