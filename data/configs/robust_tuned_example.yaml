# A team's tuning, as `fieldline config` prints it and they edited it.
mode: robust
stripes:
  noise_factor: 3.0
grouping:
  min_support: 5
