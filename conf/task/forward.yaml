# Translation, Eq. 8 with R_theta of Eq. 9; evaluated over 200 s (§5.1).
name: forward
c1: 10.0
c2: 10.0
c3: 1.0
eval_duration: 200.0
