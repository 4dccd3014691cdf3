# The shipped defaults, and the palm band generator (palm_band_generator.cpp) turned on.
generators:
  palm_band:
    enabled: true
    replace: true       # each cloud is the generator's whole belief, as force_torque's
    link: palm_link
    threshold_n: 0.5
