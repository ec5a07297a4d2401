# RoMeO-VO (always regularise) [SENSOR DEPTH] with the depth term's weight uniform in
# metres (the paper's Eq. 1, lam on every cell) instead of the disparity noise model of
# romeo_vo_sensor_always.yaml; otherwise that configuration. make table-real runs it
# beside it, so the table shows what the sensor's noise model does to the metric scale
# (romeo_vo_sensor.yaml says why the far cells matter).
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
    prior_noise: uniform
