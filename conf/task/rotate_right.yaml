# Reorientation, Eq. 10; evaluated over 400 s (§5.1).
name: rotate_right
c1: 10.0
c2: 10.0
c3: 1.0
eval_duration: 400.0
