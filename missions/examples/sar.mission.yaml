name: sar
world: sar.world.yaml
instruction: Search the three rescue areas R_s1, R_s2, and R_s3 within 60 seconds, while avoiding all no-fly zones.
stl: >-
  F_[0,60] R_s1 & F_[0,60] R_s2 & F_[0,60] R_s3 &
  G_[0,60] !R_nf1 & G_[0,60] !R_nf2 & G_[0,60] !R_nf3 & G_[0,60] !R_nf4 & G_[0,60] !R_nf5
