# ETH3D SLAM (datasets/eth3d.py, key eth3d). Indoor, 739x458, already undistorted.
# Paper appendix, table "ETH3D SLAM": one training sequence per scene, "randomly
# selected"; the paper does NOT name the recordings. A scene name resolves to the single
# <scene>_* folder present; where several are (e.g. einstein_1, einstein_2), set
# recordings.<scene>=<folder>.
adapter: romeo_harness.datasets.eth3d:Eth3dSlam  # the registry key is this file's name
data_root: data/eth3d  # holds <scene>_<N>/ folders (training sequences)
sequences: [cables, camera_shake, desk_changing, einstein, planar, mannequin_face, sfm_lab_room]
recordings:
  cables: null
  camera_shake: null
  desk_changing: null
  einstein: null
  planar: null
  mannequin_face: null
  sfm_lab_room: null
# DROID-SLAM's rule (datasets.md): resize to area ~384x512 keeping the aspect ratio
# (739x458 -> 563x349), crop bottom/right to a multiple of 8 (-> 560x344), stride 1.
resize: [563, 349]
crop: {right: 3, bottom: 5}
stride: 1
