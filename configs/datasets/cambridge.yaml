# Cambridge Landmarks (datasets/cambridge.py, key cambridge). Outdoor, handheld phone.
# Paper appendix, table "Cambridge": the six scenes. The paper does not say which video
# (seqN) of a scene it ran; a bare scene name loads the video with the most test frames,
# or scene_sequences.<Scene>=seqN. Name "<Scene>/seqN" to pick one directly.
adapter: romeo_harness.datasets.cambridge:CambridgeLandmarks  # the registry key is this file's name
data_root: data/cambridge  # holds <Scene>/{dataset_train.txt,dataset_test.txt,seqN/}
sequences: [GreatCourt, KingsCollege, OldHospital, ShopFacade, StMarysChurch, Street]
split: all  # frames of both split files, ordered by frame number
frame_rate_hz: 2.0  # the dataset's subsampling of the video (datasets/cambridge.py)
# Neither the paper nor datasets.md gives a convention: DROID's generic rule (area
# ~384x512 keeping aspect: 1920x1080 -> 591x332, crop to a multiple of 8 -> 584x328).
resize: [591, 332]
crop: {right: 7, bottom: 4}
stride: 1
