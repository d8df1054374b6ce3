# The three-link low-Reynolds swimmer (§3.2, Eq. 5).
name: swimmer
t_interval: 4.0     # §5.1: 4 s per action for the swimmer
link_length: 4.0    # the released code's links (body length 12)
params:
  n_links: 3
  drag_ratio: 2.0
  reference_link: proximal
