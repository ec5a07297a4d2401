# Synthetic pseudo-benchmarks, one per real benchmark, written in its native layout by
# `python -m harness synth --variant tiny|bench --out DIR [--seed N]`
# (datasets/synthetic/suite.py). Same seed -> byte-identical files.
#
# Per dataset: layout (writer), scene, motion, fps, the real camera (`intrinsics`, at the
# real resolution: it is resized to each variant's `size`, so field of view and principal
# point offset match the real dataset), sensor model, and sequences. A sequence may
# override `scene` / `motion` keys; other keys go to the layout writer.
# Variants set image size [height, width], frames per video and which sequences to write.
version: 1

datasets:
  kitti:
    layout: kitti
    scene: {kind: street, style: city}
    motion: {kind: car}
    fps: 10.0
    intrinsics: {width: 1241, height: 376, fx: 718.856, fy: 718.856, cx: 607.1928, cy: 185.2157}
    sensor: {exposure_ms: 2.0, exposure_sway: 0.1, vignetting: 0.15}
    sequences:
      "90": {}
      "91": {scene: {style: suburb}}

  four_seasons:
    layout: four_seasons
    scene: {kind: street, style: city}
    motion: {kind: car, speed_m_s: [8.0, 10.0]}
    fps: 30.0
    intrinsics: {width: 800, height: 400, fx: 501.4757919305817, fy: 501.4757919305817,
                 cx: 421.7953735163109, cy: 167.65799492501083}
    sensor: {grey: true, exposure_ms: 1.0, exposure_sway: 0.25, vignetting: 0.1}
    sequences:
      recording_2030-01-01_12-00-00: {gnss_scale: 0.8125}
      recording_2030-02-01_12-00-00: {gnss_scale: 1.1875, scene: {style: suburb}}

  cambridge:
    layout: cambridge
    scene: {kind: street, style: campus}
    motion: {kind: walker}
    fps: 2.0  # Cambridge frames are sampled sparsely from phone video; not in the files
    intrinsics: {width: 1920, height: 1080, fx: 1670.0, fy: 1670.0, cx: 959.5, cy: 539.5}
    sensor: {exposure_ms: 5.0, exposure_sway: 0.15, vignetting: 0.1}
    sequences:
      SynthCampus: {videos: {seq1: train, seq2: test}}

  euroc:
    layout: euroc
    scene: {kind: room, size_m: [8.0, 7.0, 3.6], n_furniture: 8, clear_radius_m: 2.6}
    motion: {kind: drone}
    fps: 20.0
    intrinsics: {width: 752, height: 480, fx: 458.654, fy: 457.296, cx: 367.215, cy: 248.375}
    sensor: {grey: true, exposure_ms: 8.0, exposure_sway: 0.2, blur_subframes: 3, vignetting: 0.35,
             shot_noise: 6.0e-4}
    sequences:
      V9_01_synth: {}
      V9_02_synth: {motion: {speed_scale: 1.6}}

  eth3d:
    layout: eth3d
    scene: {kind: room, size_m: [5.0, 4.5, 2.7], n_furniture: 5, clear_radius_m: 1.3}
    motion: {kind: handheld}
    fps: 27.1
    intrinsics: {width: 739, height: 458, fx: 726.21081542969, fy: 726.21081542969,
                 cx: 359.2048034668, cy: 202.47247314453}
    sensor: {exposure_ms: 10.0, exposure_sway: 0.1, brightness: 0.75, blur_subframes: 3,
             vignetting: 0.1}
    sequences:
      synth_lab: {}

  tum_rgbd:
    layout: tum_rgbd
    scene: {kind: room, size_m: [6.0, 5.0, 2.8], n_furniture: 6, clear_radius_m: 1.4}
    motion: {kind: handheld}
    fps: 30.0
    intrinsics: {width: 640, height: 480, fx: 517.3, fy: 516.5, cx: 318.6, cy: 255.3}
    sensor: {exposure_ms: 15.0, exposure_sway: 0.2, blur_subframes: 3, vignetting: 0.2}
    sequences:
      synth_office: {}
      synth_desk: {motion: {speed_scale: 1.5}}

variants:
  tiny:  # CI: whole suite in a few seconds on 2 cores
    kitti: {size: [64, 208], frames: 32, sequences: ["90"]}
    four_seasons: {size: [48, 96], frames: 32, sequences: [recording_2030-01-01_12-00-00]}
    cambridge: {size: [54, 96], frames: 24, sequences: [SynthCampus]}
    euroc: {size: [64, 100], frames: 32, sequences: [V9_01_synth]}
    eth3d: {size: [60, 96], frames: 32, sequences: [synth_lab]}
    tum_rgbd: {size: [60, 80], frames: 32, sequences: [synth_office]}
  ladder:  # CI: the VO correctness ladder's rungs (tests/methods_vo/test_ladder_rungs.py)
    kitti: {size: [96, 320], frames: 60, sequences: ["90"]}
    eth3d: {size: [240, 384], frames: 80, sequences: [synth_lab]}
    tum_rgbd: {size: [240, 320], frames: 80, sequences: [synth_desk]}
  bench:  # 240x320-class images, 100-300 frames per video
    kitti: {size: [96, 320], frames: 200, sequences: ["90", "91"]}
    four_seasons: {size: [160, 320], frames: 240,
                   sequences: [recording_2030-01-01_12-00-00, recording_2030-02-01_12-00-00]}
    cambridge: {size: [180, 320], frames: 100, sequences: [SynthCampus]}
    euroc: {size: [240, 376], frames: 200, sequences: [V9_01_synth, V9_02_synth]}
    eth3d: {size: [240, 384], frames: 200, sequences: [synth_lab]}
    tum_rgbd: {size: [240, 320], frames: 200, sequences: [synth_office, synth_desk]}
