# RoMeO-VO with the sensor depth prior and the depth term on for every keyframe: the
# paper's adaptive gate is built to switch a learned prior off where it is wrong, and its
# 12-keyframe warm-up leaves the start unregularised; a depth sensor's error is of another
# kind. Everything else is RoMeO-VO [SENSOR DEPTH]'s (romeo_vo_sensor.yaml), lam 5 for the
# sensor's noise, its disparity noise model, no MVS and the prior read at cell centres
# included: an ablation of the gate on real depth.
method: romeo_vo
conf:
  mono:
    model: sensor
  oracle_fallback: false
  guidance:
    regularization: always
    lam: 5.0
    use_mvs: false
    prior_sampling: centre
    prior_noise: disparity
