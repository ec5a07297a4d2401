# Regression baseline for `python -m harness regress` (make regress).
# `results` is generated: rewrite it with `python -m harness regress --update`.
# A metric regresses when worse than its value here by more than
# max(abs, rel * |value|) from `tolerances` (key `default` covers the rest).
experiment: ../experiments/regress.yaml
metrics: null
tolerances:
  default:
    abs: 1.0e-06
    rel: 0.01
    direction: null
  tracking_rate_pct:
    abs: 0.0
    rel: 0.0
    direction: null
results:
- method: constant_velocity
  dataset: cambridge
  sequence: SynthCampus/seq1
  status: ok
  ate_rmse_m: 1.2971811497590213
  rte_rmse_m: 0.2065327453183773
  sim3_scale: 1.3710843391157148
  rpe_trans_rmse_m: 0.46730551495974126
  rpe_rot_rmse_deg: 1.0373203730611242
  tracking_rate_pct: 100.0
- method: constant_velocity
  dataset: cambridge
  sequence: SynthCampus/seq2
  status: ok
  ate_rmse_m: 0.9077764059709175
  rte_rmse_m: 0.23286476669016473
  sim3_scale: 1.2542410166255005
  rpe_trans_rmse_m: 0.48727188410675776
  rpe_rot_rmse_deg: 1.2810741078835206
  tracking_rate_pct: 100.0
- method: constant_velocity
  dataset: eth3d
  sequence: synth_lab
  status: ok
  ate_rmse_m: 0.2642367760647004
  rte_rmse_m: 0.012558489381044606
  sim3_scale: 0.22524469811559525
  rpe_trans_rmse_m: 0.03604353576538516
  rpe_rot_rmse_deg: 0.5489540846165674
  tracking_rate_pct: 100.0
- method: constant_velocity
  dataset: euroc
  sequence: V9_01_synth
  status: ok
  ate_rmse_m: 0.15578266744112834
  rte_rmse_m: 0.04795190468499377
  sim3_scale: 0.6789231483747533
  rpe_trans_rmse_m: 0.022031613564485384
  rpe_rot_rmse_deg: 0.48456986122245777
  tracking_rate_pct: 100.0
- method: constant_velocity
  dataset: four_seasons
  sequence: recording_2030-01-01_12-00-00
  status: ok
  ate_rmse_m: 0.5349353911422352
  rte_rmse_m: 0.003175420434544718
  sim3_scale: 0.8255860772624719
  rpe_trans_rmse_m: 0.14572939946711794
  rpe_rot_rmse_deg: 0.03089529949733077
  tracking_rate_pct: 100.0
- method: constant_velocity
  dataset: kitti
  sequence: '90'
  status: ok
  ate_rmse_m: 0.05096431247788955
  rte_rmse_m: 0.04615035645100194
  sim3_scale: 0.9976582618502616
  rpe_trans_rmse_m: 0.02299235544818955
  rpe_rot_rmse_deg: 0.14625776364796256
  tracking_rate_pct: 100.0
- method: constant_velocity
  dataset: tum_rgbd
  sequence: rgbd_dataset_freiburg1_synth_office
  status: ok
  ate_rmse_m: 0.2819833245095688
  rte_rmse_m: 0.005719509224536164
  sim3_scale: 0.08388995310188772
  rpe_trans_rmse_m: 0.03588024329418422
  rpe_rot_rmse_deg: 0.4670643850713262
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: cambridge
  sequence: SynthCampus/seq1
  status: ok
  ate_rmse_m: 0.010665213001667683
  rte_rmse_m: 0.010116379341009826
  sim3_scale: 1.0007135767791755
  rpe_trans_rmse_m: 0.006528699567327391
  rpe_rot_rmse_deg: 0.1596296896990486
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: cambridge
  sequence: SynthCampus/seq2
  status: ok
  ate_rmse_m: 0.0072454216800679795
  rte_rmse_m: 0.0072092116579975845
  sim3_scale: 0.9998331273678903
  rpe_trans_rmse_m: 0.006418336582755831
  rpe_rot_rmse_deg: 0.15954565376246216
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: eth3d
  sequence: synth_lab
  status: ok
  ate_rmse_m: 0.007683177152820204
  rte_rmse_m: 0.0052837577064612905
  sim3_scale: 0.9329205516988708
  rpe_trans_rmse_m: 0.0062871952353793295
  rpe_rot_rmse_deg: 0.157897587711397
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: euroc
  sequence: V9_01_synth
  status: ok
  ate_rmse_m: 0.005913895356211953
  rte_rmse_m: 0.00582165503331464
  sim3_scale: 1.0032928591995822
  rpe_trans_rmse_m: 0.006281977286962995
  rpe_rot_rmse_deg: 0.15788509175733192
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: four_seasons
  sequence: recording_2030-01-01_12-00-00
  status: ok
  ate_rmse_m: 0.008780578018230562
  rte_rmse_m: 0.008545601347126867
  sim3_scale: 1.0007975120156372
  rpe_trans_rmse_m: 0.006432344272523133
  rpe_rot_rmse_deg: 0.19352685703534722
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: kitti
  sequence: '90'
  status: ok
  ate_rmse_m: 0.020131803151605444
  rte_rmse_m: 0.020061548975756897
  sim3_scale: 1.000182453016379
  rpe_trans_rmse_m: 0.006169279413677263
  rpe_rot_rmse_deg: 0.1579201991867892
  tracking_rate_pct: 100.0
- method: gt_noisy
  dataset: tum_rgbd
  sequence: rgbd_dataset_freiburg1_synth_office
  status: ok
  ate_rmse_m: 0.005686335177929102
  rte_rmse_m: 0.005176716680944125
  sim3_scale: 0.916811422143567
  rpe_trans_rmse_m: 0.006283676806939191
  rpe_rot_rmse_deg: 0.15793300406621782
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: cambridge
  sequence: SynthCampus/seq1
  status: ok
  ate_rmse_m: 0.9499930919821862
  rte_rmse_m: 0.010116379341009889
  sim3_scale: 1.25089197097397
  rpe_trans_rmse_m: 0.13790224336796672
  rpe_rot_rmse_deg: 0.1596296896990486
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: cambridge
  sequence: SynthCampus/seq2
  status: ok
  ate_rmse_m: 0.866393806159724
  rte_rmse_m: 0.007209211657997572
  sim3_scale: 1.2497914092098623
  rpe_trans_rmse_m: 0.12767573598132434
  rpe_rot_rmse_deg: 0.15954565376246216
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: eth3d
  sequence: synth_lab
  status: ok
  ate_rmse_m: 0.01225086368414234
  rte_rmse_m: 0.005283757706461312
  sim3_scale: 1.166150689623589
  rpe_trans_rmse_m: 0.00520974896814108
  rpe_rot_rmse_deg: 0.157897587711397
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: euroc
  sequence: V9_01_synth
  status: ok
  ate_rmse_m: 0.0644967051135574
  rte_rmse_m: 0.00582165503331461
  sim3_scale: 1.2541160739994772
  rpe_trans_rmse_m: 0.00868479193365634
  rpe_rot_rmse_deg: 0.15788509175733192
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: four_seasons
  sequence: recording_2030-01-01_12-00-00
  status: ok
  ate_rmse_m: 0.5080966163385314
  rte_rmse_m: 0.008545601347126766
  sim3_scale: 1.2509968900195463
  rpe_trans_rmse_m: 0.1374983681862912
  rpe_rot_rmse_deg: 0.19352685703534722
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: kitti
  sequence: '90'
  status: ok
  ate_rmse_m: 1.8438001819776617
  rte_rmse_m: 0.02006154897575694
  sim3_scale: 1.2502280662704741
  rpe_trans_rmse_m: 0.19962061904625036
  rpe_rot_rmse_deg: 0.1579201991867892
  tracking_rate_pct: 100.0
- method: gt_noisy_scaled
  dataset: tum_rgbd
  sequence: rgbd_dataset_freiburg1_synth_office
  status: ok
  ate_rmse_m: 0.006141157118414639
  rte_rmse_m: 0.005176716680944089
  sim3_scale: 1.1460142776794593
  rpe_trans_rmse_m: 0.005085132352855539
  rpe_rot_rmse_deg: 0.15793300406621782
  tracking_rate_pct: 100.0
