# RoMeO-VO (always regularise) [SENSOR DEPTH] with the paper's lambda, 0.05, tuned for
# DPT-Hybrid's ~10 % depth error, instead of the 5 its sensor configurations take for a
# ~1 % sensor (romeo_vo_sensor.yaml says why), and uniform over the cells as the paper's
# Eq. 1 has it; otherwise romeo_vo_sensor_always. make table-real runs it beside them,
# so the table shows what the paper's term does to the metric scale.
method: romeo_vo
conf:
  mono:
    model: sensor
  oracle_fallback: false
  guidance:
    regularization: always
    lam: 0.05
    use_mvs: false
    prior_sampling: centre
    prior_noise: uniform
