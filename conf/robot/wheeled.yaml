# The wheeled three-link nonholonomic snake (§3.1, Eq. 4).
name: wheeled
t_interval: 2.0     # §5.1: 2 s per action for the wheeled robot
link_length: 2.0    # R, the authors' released code
params:
  singularity_margin: 0.1
